#include "svg360/exe/commands.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdlib>
#include <iomanip>
#include <thread>
#include <iostream>
#include <memory>

#include "svg360/color/color.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/svg/drawing.h"
#include "svg360/util/error.h"

namespace svg360::cli {

namespace {

// A test hook for `svg360 batch`'s fault tests: when SVG360_TEST_CRASH_ON or SVG360_TEST_HANG_ON
// names this input's file name, the run aborts (SIGABRT) or sleeps until it is killed, so a test
// can give a batch one crashing and one hanging item without a crafted exploit.
void RunTestFaultHook(const std::string& input) {
  const std::string name = std::filesystem::path(input).filename().string();
  if (const char* crash = std::getenv("SVG360_TEST_CRASH_ON"); crash && name == crash) std::abort();
  if (const char* hang = std::getenv("SVG360_TEST_HANG_ON"); hang && name == hang) {
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

}  // namespace

Action AddRunCommand(CLI::App& cmd, const GlobalOptions& global) {
  auto input = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  cmd.add_option("input", *input, "input SVG file")->required();
  cmd.add_option("-o,--output", *output, "output folder (written atomically)")->required();
  cmd.add_flag("--force", *force, "replace an existing output folder");
  const RunOptionSet set = AddRunOptions(cmd, global, /*with_exports=*/true);
  return [set, input, output, force]() {
    RunOptions options = set.resolve();
    options.output.force = *force;
    RunTestFaultHook(*input);
    const RunSummary summary = RunPipeline(*input, *output, options);
    const StageTimes& s = summary.seconds;
    spdlog::info(
        "wrote {}: {} parts, {} views, {} triangles, {} paths; stages took {:.2f} s (input {:.2f}, lift {:.2f}, "
        "views {:.2f} wall: render {:.2f} + vectorize {:.2f} CPU s), then {:.2f} s writing the other files",
        *output, summary.parts, summary.views, summary.triangles, summary.paths, s.total, s.input, s.lift,
        s.views, s.render_cpu, s.vectorize_cpu, s.write);
    return 0;
  };
}

Action AddInspectCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::string input, parts = "elements";
    bool json = false;
    InputOptions options;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("input", state->input, "input SVG file")->required();
  cmd.add_flag("--json", state->json, "print JSON for machines");
  AddInputOptions(cmd, state->options, state->parts);
  return [state, &global]() {
    state->options.parts = ValueNamed(kPartModeNames, state->parts, "--parts");
    ThreadScope threads(global.threads);
    const Drawing drawing = LoadDrawing(state->input, state->options);
    if (!global.debug_dir.empty()) WriteInputDebug(drawing, global.debug_dir);
    if (state->json) {
      nlohmann::json j = {{"file", state->input},
                          {"canvas",
                           {{"view_box", {drawing.doc.view_x, drawing.doc.view_y, drawing.doc.view_width, drawing.doc.view_height}},
                            {"size", drawing.size()},
                            {"scale", drawing.canvas.scale}}},
                          {"foreground_pixels", drawing.ForegroundPixels()},
                          {"parts", PartsToJson(drawing)},
                          {"palette", PaletteToJson(drawing)},
                          {"warnings", drawing.doc.warnings}};
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::cout << state->input << "\n  canvas: viewBox " << drawing.doc.view_x << " " << drawing.doc.view_y << " "
              << drawing.doc.view_width << " " << drawing.doc.view_height << " -> " << drawing.size() << " x "
              << drawing.size() << " px (" << drawing.canvas.scale << " px/unit)\n";
    std::cout << "  parts: " << drawing.parts.size() << "   foreground pixels: " << drawing.ForegroundPixels() << "\n";
    std::cout << "  label  id                    tag       fill        opacity  visible  coverage\n";
    for (const Part& p : drawing.parts) {
      std::cout << "  " << std::setw(5) << p.label << "  " << std::left << std::setw(20) << p.id.substr(0, 20) << "  "
                << std::setw(8) << p.tag << "  " << std::setw(10) << ToHex(p.color)
                << (p.fill.kind == Paint::Kind::kGradient ? "g" : " ") << std::right << std::setw(8)
                << std::setprecision(3) << p.opacity << std::setw(9) << p.visible_area << std::setw(10)
                << p.coverage_area << "\n";
    }
    std::cout << "  palette:";
    for (const PaletteEntry& e : drawing.palette) std::cout << " " << ToHex(e.color) << "(" << int64_t(e.weight) << ")";
    std::cout << "\n";
    for (const auto& w : drawing.doc.warnings) std::cout << "  warning: " << w << "\n";
    return 0;
  };
}

std::vector<std::filesystem::path> CollectSvgFiles(const std::vector<std::string>& inputs, const std::string& command) {
  std::vector<std::filesystem::path> files;
  for (const std::string& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      for (const auto& e : std::filesystem::directory_iterator(in))
        if (e.path().extension() == ".svg") files.push_back(e.path());
    } else if (std::filesystem::exists(in)) {
      files.push_back(in);
    } else {
      throw InputError(in + ": no such file or folder");
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(command + ": no SVG files given");
  return files;
}

}  // namespace svg360::cli
