// `svg360 ablation`: its options, then eval/ablation.h does the work (the propagation modes of
// SVG360 §3.2 against the asset's own part ids) and the report and the JSON are written.
#include <iostream>

#include "svg360/eval/ablation.h"
#include "svg360/exe/commands.h"

namespace fs = std::filesystem;

namespace svg360::cli {

Action AddAblationCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    int size = 512;
    std::string grid = "default", report = "docs/ablation.md", json = "bench/ablation.json";
    std::vector<std::string> modes;
    bool svg_metrics = false;
    SegmentOptions segment;
    std::string depth_model = "object";
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "SVG files or folders of them")->required();
  cmd.add_option("--size", state->size, "view side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->grid, "views (as for run)")->capture_default_str();
  cmd.add_option("--report", state->report, "Markdown report to write")->capture_default_str();
  cmd.add_option("--json", state->json, "JSON results to write")->capture_default_str();
  cmd.add_option("--modes", state->modes,
                 "modes to run (default all): " + AblationModeNames());
  cmd.add_option("--depth-tolerance", state->segment.depth_tolerance_px, "geometric read: depth agreement in pixels")
      ->capture_default_str();
  cmd.add_option("--depth-step", state->segment.depth_step_px, "residuals: depth jump between surfaces in pixels")
      ->capture_default_str();
  cmd.add_option("--color-tolerance", state->segment.color_tolerance, "geometric read: colour agreement (CIELAB)")
      ->capture_default_str();
  cmd.add_option("--memory-views", state->segment.memory_views, "memory views per target (k)")->capture_default_str();
  cmd.add_option("--memory-radius", state->segment.memory_radius_deg, "memory radius (tau, degrees)")->capture_default_str();
  cmd.add_option("--depth-model", state->depth_model, "the lift's depth model: object | parts")->capture_default_str();
  cmd.add_flag("--svg-metrics", state->svg_metrics, "also run the whole pipeline per mode and take eval's metrics");
  return [state, &global]() {
    AblationOptions options;
    options.size = state->size;
    options.grid = state->grid;
    options.modes = state->modes;
    options.svg_metrics = state->svg_metrics;
    options.segment = state->segment;
    options.depth_model = ValueNamed(kDepthModelNames, state->depth_model, "--depth-model");
    options.threads = global.threads;
    const BenchReport report = RunAblation(CollectSvgFiles(state->inputs, "ablation"), options);
    WriteReportFile(state->json, report.json);
    WriteReportFile(state->report, report.markdown);
    std::cout << report.markdown;
    return 0;
  };
}

}  // namespace svg360::cli
