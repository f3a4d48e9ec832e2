// `svg360 bench`: its options, then eval/bench_run.h measures every file (each in a child process)
// and prints the table; --json writes all the figures.
#include "svg360/eval/bench_run.h"
#include "svg360/eval/report.h"
#include "svg360/exe/commands.h"

namespace fs = std::filesystem;

namespace svg360::cli {

Action AddBenchCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    RunOptions options;
    int roundtrip_every = 5;
    std::string json_out;
    std::string frame = "canvas";
    std::string baseline;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "SVG files or folders of SVGs")->required();
  cmd.add_option("--size", state->options.input.size, "raster side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->options.grid, "views (see svg360 run --help)")->capture_default_str();
  cmd.add_option("--roundtrip-every", state->roundtrip_every, "round-trip every N-th view (0 = off)")
      ->capture_default_str();
  cmd.add_option("--json", state->json_out, "also write all figures to this JSON file");
  cmd.add_option("--frame", state->frame, "view frame (see svg360 run --help)")->capture_default_str();
  cmd.add_option("--baseline", state->baseline,
                 "another svg360 binary (an earlier build) timed on every file in the same run; adds its total and the speedup");
  return [state, &global]() {
    BenchOptions options;
    options.run = state->options;
    options.run.frame = ValueNamed(kFrameModeNames, state->frame, "--frame");
    options.run.threads = global.threads;
    options.roundtrip_every = state->roundtrip_every;
    options.baseline = state->baseline;
    const nlohmann::json results = RunBench(CollectSvgFiles(state->inputs, "bench"), options);
    if (!state->json_out.empty()) WriteReportFile(state->json_out, results.dump(2) + "\n");
    return 0;
  };
}

}  // namespace svg360::cli
