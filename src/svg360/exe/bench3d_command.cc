// `svg360 bench-3d`: its options, then eval/bench3d.h does the work (the lift judged against real
// 3D) and the report and the JSON are written.
#include <iostream>
#include <iterator>
#include <sstream>

#include "svg360/eval/bench3d.h"
#include "svg360/exe/commands.h"
#include "svg360/exe/run_flags.h"

namespace fs = std::filesystem;

namespace svg360::cli {

Action AddBench3dCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs, rows, sheet_rows = {"default"};
    std::string base_flags;
    std::string report = "docs/novel-views.md", json = "bench/novel-views.json", sheets = "docs/novel-views";
    NovelViewScoreOptions score;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "ground-truth model folders (with gt.json), or folders of them")->required();
  cmd.add_option("--rows", state->rows, "rows to run (default all but told-yaw): default no-depth-prior parts inflate round revolve extrude card oracle, told-yaw (--drawing-yaw from gt.json), depth:S (--no-depth-prior --depth-scale S)");
  cmd.add_option("--sheet-rows", state->sheet_rows, "rows drawn under the true views in each model's sheet")
      ->capture_default_str();
  cmd.add_option("--report", state->report, "Markdown report to write ('' = none)")->capture_default_str();
  cmd.add_option("--json", state->json, "JSON results to write ('' = none)")->capture_default_str();
  cmd.add_option("--sheets", state->sheets, "folder for the per-model sheets ('' = none)")->capture_default_str();
  cmd.add_option("--base-flags", state->base_flags,
                 "svg360 run flags every row starts from, in one argument (--base-flags \"--max-side-area 0.6\")");
  cmd.add_option("--max-shift", state->score.max_shift, "largest translation tried, pixels")->capture_default_str();
  cmd.add_option("--delta-e", state->score.delta_e, "CIEDE2000 below which colours agree")->capture_default_str();
  return [state, &global]() {
    Bench3dOptions options;
    options.rows = state->rows;
    options.sheet_rows = state->sheet_rows;
    options.report = state->report;
    options.sheets = state->sheets;
    options.score = state->score;
    options.threads = global.threads;
    if (!state->base_flags.empty()) {
      std::istringstream words(state->base_flags);
      const std::vector<std::string> flags{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
      options.base = ParseRunFlagList(flags, global, "--base-flags");
    }
    const BenchReport report = RunBench3d(CollectModelFolders(state->inputs), options);
    WriteReportFile(state->json, report.json);
    WriteReportFile(state->report, report.markdown);
    std::cout << report.markdown;
    return 0;
  };
}

}  // namespace svg360::cli
