// `svg360 bench-splat`: its options, then eval/bench_splat.h times splatting against the mesh
// rasterizer; --json writes the figures.
#include "svg360/eval/bench_splat.h"
#include "svg360/eval/report.h"
#include "svg360/exe/commands.h"

namespace svg360::cli {

Action AddBenchSplatCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::string input, ply, json_out, grid = "default", filter = "antialiased";
    size_t count = 530000;  // the lattice rounds per triangle: about 526 000 on the bundled dolphin
    int size = 512;
    bool single_thread = true;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("input", state->input, "SVG to lift (its mesh is the baseline; its Gaussians are splatted)")->required();
  cmd.add_option("--count", state->count, "Gaussians to make from the lifted surface")->capture_default_str();
  cmd.add_option("--ply", state->ply, "splat this PLY instead (our axes, already in object units)");
  cmd.add_option("--size", state->size, "view side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->grid, "views (see svg360 run --help)")->capture_default_str();
  cmd.add_flag("!--no-single-thread", state->single_thread, "skip the one-thread run (it takes as long as the rest)");
  cmd.add_option("--splat-filter", state->filter, "reference | antialiased")->capture_default_str();
  cmd.add_option("--json", state->json_out, "also write the figures to this JSON file");
  return [state, &global]() {
    SplatBenchOptions options;
    options.input = state->input;
    options.ply = state->ply;
    options.count = state->count;
    options.size = state->size;
    options.grid = state->grid;
    options.filter = ValueNamed(kSplatFilterNames, state->filter, "--splat-filter");
    options.single_thread = state->single_thread;
    options.threads = global.threads;
    const nlohmann::json figures = RunSplatBench(options);
    if (!state->json_out.empty()) WriteReportFile(state->json_out, figures.dump(2) + "\n");
    return 0;
  };
}

}  // namespace svg360::cli
