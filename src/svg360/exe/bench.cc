// `svg360 bench`: runs the stages on every SVG of a folder, each in its own child process so
// that its peak memory is its own, and prints per-stage timings (median and max), paths per
// view and round-trip fidelity figures. A benchmark, not a test: the machine's load shows.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "svg360/eval/roundtrip.h"
#include "svg360/exe/commands.h"
#include "svg360/exe/report.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/refine/refine.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

namespace fs = std::filesystem;

namespace svg360::cli {

std::vector<fs::path> CollectSvgFiles(const std::vector<std::string>& inputs, const std::string& command) {
  std::vector<fs::path> files;
  for (const std::string& in : inputs) {
    if (fs::is_directory(in)) {
      for (const auto& e : fs::directory_iterator(in))
        if (e.path().extension() == ".svg") files.push_back(e.path());
    } else if (fs::exists(in)) {
      files.push_back(in);
    } else {
      throw InputError(in + ": no such file or folder");
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(command + ": no SVG files given");
  return files;
}

namespace {

nlohmann::json MeasureOne(const fs::path& file, const RunOptions& options, int roundtrip_every) {
  ThreadScope threads(options.threads);
  const StageResults r = RunStages(file, options);
  nlohmann::json j = {{"file", file.filename().string()},
                      {"parts", r.drawing.parts.size()},
                      {"triangles", r.asset.mesh.faces.size()},
                      {"views", r.views.size()},
                      {"view_px", r.asset.view_size},
                      {"paths_per_view", double(r.PathCount()) / r.views.size()},
                      {"seconds",
                       {{"input", r.seconds.input},
                        {"lift", r.seconds.lift},
                        {"lift_render_wall", r.seconds.lift + r.seconds.views},
                        {"views_wall", r.seconds.views},
                        {"render_cpu", r.seconds.render_cpu},
                        {"vectorize_refine_cpu", r.seconds.vectorize_cpu},
                        {"total", r.seconds.total}}}};
  if (roundtrip_every > 0) {
    double min_iou = 1, weighted = 0, delta = 0, cracks = 0;
    int count = 0;
    for (size_t i = 0; i < r.views.size(); i += roundtrip_every) {
      const RoundTrip rt = CompareRoundTrip(WriteViewSvg(r.vectors[i], r.drawing.parts), r.renders[i], r.drawing.parts);
      min_iou = std::min(min_iou, rt.min_part_iou);
      weighted += rt.weighted_part_iou;
      delta += rt.mean_delta_e;
      cracks = std::max(cracks, rt.crack_fraction);
      ++count;
    }
    j["roundtrip"] = {{"views", count},
                      {"min_part_iou", min_iou},
                      {"mean_weighted_part_iou", weighted / count},
                      {"mean_delta_e", delta / count},
                      {"max_crack_fraction", cracks}};
  }
  return j;
}

// Runs MeasureOne in a child process; adds the child's peak resident memory.
nlohmann::json MeasureInChild(const fs::path& file, const RunOptions& options, int roundtrip_every) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    std::string text;
    int code = 0;
    try {
      text = MeasureOne(file, options, roundtrip_every).dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"file", file.filename().string()}, {"error", e.what()}}.dump();
      code = 3;
    }
    const char* p = text.data();
    size_t left = text.size();
    while (left > 0) {
      const ssize_t w = write(fds[1], p, left);
      if (w <= 0) break;
      p += w;
      left -= size_t(w);
    }
    close(fds[1]);
    _exit(code);
  }
  close(fds[1]);
  std::string text;
  char buffer[4096];
  ssize_t got;
  while ((got = read(fds[0], buffer, sizeof buffer)) > 0) text.append(buffer, size_t(got));
  close(fds[0]);
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  nlohmann::json j = text.empty() ? nlohmann::json{{"file", file.filename().string()}, {"error", "child crashed"}}
                                  : nlohmann::json::parse(text);
  j["peak_mib"] = usage.ru_maxrss / 1024.0;
  return j;
}

}  // namespace

Action AddBenchCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    RunOptions options;
    int roundtrip_every = 5;
    std::string json_out;
    std::string frame = "canvas";
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "SVG files or folders of SVGs")->required();
  cmd.add_option("--size", state->options.input.size, "raster side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->options.grid, "views (see svg360 run --help)")->capture_default_str();
  cmd.add_option("--roundtrip-every", state->roundtrip_every, "round-trip every N-th view (0 = off)")
      ->capture_default_str();
  cmd.add_option("--json", state->json_out, "also write all figures to this JSON file");
  cmd.add_option("--frame", state->frame, "view frame (see svg360 run --help)")->capture_default_str();
  return [state, &global]() {
    const std::vector<fs::path> files = CollectSvgFiles(state->inputs, "bench");
    state->options.frame = ParseFrameMode(state->frame);
    state->options.threads = global.threads;
    state->options.Check();
    std::printf("%-36s %5s %7s %6s %6s %6s %6s %9s %7s %7s %6s %7s\n", "file", "parts", "tris", "viewpx", "paths", "input", "lift",
                "lift+rend", "render", "vector", "total", "peakMiB");
    nlohmann::json all = nlohmann::json::array();
    std::map<std::string, std::vector<double>> columns;
    for (const fs::path& file : files) {
      const nlohmann::json j = MeasureInChild(file, state->options, state->roundtrip_every);
      all.push_back(j);
      if (j.contains("error")) {
        std::printf("%-36s error: %s\n", file.filename().string().substr(0, 36).c_str(),
                    j["error"].get<std::string>().c_str());
        continue;
      }
      const auto& s = j["seconds"];
      std::printf("%-36s %5d %7d %6d %6.1f %6.2f %6.2f %9.2f %7.2f %7.2f %6.2f %7.0f\n",
                  file.filename().string().substr(0, 36).c_str(), j["parts"].get<int>(), j["triangles"].get<int>(),
                  j["view_px"].get<int>(),
                  j["paths_per_view"].get<double>(), s["input"].get<double>(), s["lift"].get<double>(),
                  s["lift_render_wall"].get<double>(), s["render_cpu"].get<double>(),
                  s["vectorize_refine_cpu"].get<double>(), s["total"].get<double>(), j["peak_mib"].get<double>());
      for (const char* key : {"input", "lift", "lift_render_wall", "views_wall", "render_cpu", "vectorize_refine_cpu", "total"})
        columns[key].push_back(s[key].get<double>());
      columns["peak_mib"].push_back(j["peak_mib"].get<double>());
      columns["view_px"].push_back(j["view_px"].get<double>());
      columns["paths_per_view"].push_back(j["paths_per_view"].get<double>());
      if (j.contains("roundtrip")) {
        for (const char* key : {"min_part_iou", "mean_weighted_part_iou", "mean_delta_e", "max_crack_fraction"})
          columns[std::string("rt_") + key].push_back(j["roundtrip"][key].get<double>());
      }
    }
    std::printf("\n%-26s %10s %10s %10s\n", "figure", "median", "max", "min");
    nlohmann::json summary;
    for (const auto& [key, values] : columns) {
      const double med = Median(values), mx = *std::max_element(values.begin(), values.end()),
                   mn = *std::min_element(values.begin(), values.end());
      std::printf("%-26s %10.3f %10.3f %10.3f\n", key.c_str(), med, mx, mn);
      summary[key] = {{"median", med}, {"max", mx}, {"min", mn}};
    }
    std::printf("(%zu files; seconds are wall time unless _cpu; lift_render_wall = lift + the per-view loop)\n",
                files.size());
    if (!state->json_out.empty()) {
      std::ofstream(state->json_out) << nlohmann::json{{"files", all}, {"summary", summary}}.dump(2) << "\n";
    }
    return 0;
  };
}

}  // namespace svg360::cli
