// The svg360 command line. Exit codes: 0 success, 2 bad input or usage (one line on stderr that
// names the file and the problem), 1 internal error, 130 interrupted.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <map>

#include "svg360/exe/commands.h"
#include "svg360/util/error.h"
#include "svg360/util/heap.h"
#include "svg360/util/progress.h"

int main(int argc, char** argv) {
  using namespace svg360;
  // One heap for every thread, its first 256 MiB on transparent huge pages: page faults were
  // 8-20 % of a run (heap.h, issue 20).
  PrepareHeap();
  InstallInterruptHandlers();
  auto logger = spdlog::stderr_color_mt("svg360");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("svg360: %^%l%$: %v");
  spdlog::set_level(spdlog::level::warn);

  CLI::App app{"svg360: one SVG in, a consistent family of editable multiview SVGs out"};
  app.require_subcommand(1);
  app.fallthrough();
  cli::GlobalOptions global;
  app.add_option("--threads", global.threads, "worker threads, 0 = all cores")->capture_default_str();
  app.add_flag("-v,--verbose", global.verbose, "progress and timings on stderr");
  app.add_option("--debug-dir", global.debug_dir, "dump every stage's intermediates (PNG/JSON) here");

  std::map<CLI::App*, cli::Action> actions;
  auto add = [&](const char* name, const char* help, auto adder) {
    CLI::App* sub = app.add_subcommand(name, help);
    actions[sub] = adder(*sub, global);
  };
  add("run", "lift, render, vectorize and refine one SVG into a family of view SVGs", cli::AddRunCommand);
  add("inspect", "print the canvas, part table and palette of one SVG", cli::AddInspectCommand);
  add("edit", "recolour, remove, rename or re-lift (depth, shape, sticker) a part in every view of a family at once", cli::AddEditCommand);
  add("sprites", "the sprite sheet of a family's pitch ring as its view SVGs draw it (after edits)", cli::AddSpritesCommand);
  add("serve", "a local web app: drop SVGs, turn their families, fix the lift part by part", cli::AddServeCommand);
  add("eval", "family metrics (path/colour consistency, drift, front fidelity, continuity)", cli::AddEvalCommand);
  add("compare", "alpha IoU, SSIM and CIEDE2000 between two renderings (PNG or SVG)", cli::AddCompareCommand);
  add("ablation", "propagation modes (--segmentation) scored against the asset's own part ids", cli::AddAblationCommand);
  add("bench", "time every stage over a folder of SVGs (medians, max, peak memory)", cli::AddBenchCommand);
  add("fidelity", "judge view 0 against the drawing for every SVG given (view 0 IoU, colour, parts)", cli::AddFidelityCommand);
  add("bench-splat", "time CPU splatting of a Gaussian asset against the mesh rasterizer", cli::AddBenchSplatCommand);
  add("batch", "turn a catalogue of SVGs into families: one child process per item, a resumable ledger, shards",
      cli::AddBatchCommand);
  add("batch-report", "merge batch ledgers (shards) into one summary and a catalogue page", cli::AddBatchReportCommand);
  add("corpus", "turn a clone of quaternius-showcase into the lift's corpus (cases like gt3d's)", cli::AddCorpusCommand);
  add("bench-3d", "score the lift's views against real 3D ground truth (../shared/data/gt3d)", cli::AddBench3dCommand);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "svg360: " << e.what() << " (see svg360 --help)\n";
    return 2;
  }
  if (global.verbose) spdlog::set_level(spdlog::level::info);
  try {
    for (auto& [sub, action] : actions) {
      if (sub->parsed()) return action();
    }
    return 2;
  } catch (const Interrupted&) {
    std::cerr << "svg360: interrupted; nothing was written\n";
    return 130;
  } catch (const InputError& e) {
    std::cerr << "svg360: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "svg360: internal error: " << e.what() << "\n";
    return 1;
  }
}
