// `svg360 fidelity INPUTS...`: eval/fidelity.h runs every SVG and judges its view 0 against the
// drawing; the report (Markdown) and the JSON are written, and with --check the exit status says
// whether every drawing passed or failed as listed (--known-failures).
#include <iostream>

#include "svg360/eval/fidelity.h"
#include "svg360/exe/commands.h"

namespace svg360::cli {

Action AddFidelityCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    std::string report, json, known_failures;
    FidelityOptions options;
    bool check = false;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "SVG files or folders of them")->required();
  cmd.add_option("--size", state->options.run.input.size, "raster side in pixels, as for run")->capture_default_str();
  cmd.add_option("--grid", state->options.run.grid, "views, as for run")->capture_default_str();
  cmd.add_option("--min-iou", state->options.min_alpha_iou, "view 0's alpha IoU a drawing needs")->capture_default_str();
  cmd.add_option("--max-delta-e", state->options.max_delta_e, "the most mean CIEDE2000 over its foreground")
      ->capture_default_str();
  cmd.add_option("--known-failures", state->known_failures, "NAME<TAB>why per line: drawings known to fail");
  cmd.add_option("--report", state->report, "Markdown report to write");
  cmd.add_option("--json", state->json, "JSON results to write");
  cmd.add_flag("--check", state->check, "exit 1 when a drawing fails unlisted or a listed one passes");
  return [state, &global]() {
    FidelityOptions options = state->options;
    options.run.threads = global.threads;
    if (!state->known_failures.empty()) options.known_failures = ReadKnownFailures(state->known_failures);
    const FidelityResult result = RunFidelity(CollectSvgFiles(state->inputs, "fidelity"), options);
    WriteReportFile(state->json, result.report.json);
    WriteReportFile(state->report, result.report.markdown);
    std::cout << result.report.markdown;
    if (state->check && result.unexpected > 0) {
      std::cerr << "svg360 fidelity: " << result.unexpected << " drawing(s) did not do as listed\n";
      return 1;
    }
    return 0;
  };
}

}  // namespace svg360::cli
