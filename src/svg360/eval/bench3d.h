// `svg360 bench-3d`'s work: the lift judged against real 3D (issue 16). Every model folder (as
// ../shared/data/gt3d's) holds a drawing (input.svg), its true views at the default cameras
// (views/NNN.png, gt.json) and the model itself (model.glb). Each row lifts the drawing its own
// way, renders every camera at the truth's scale (--frame input) and scores each view against the
// truth (ScoreNovelView). Rows: the default lift, each --shape, the flat card and the oracle (the
// true model through our own renderer: the ceiling, and a check of the scorer).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "svg360/eval/novel_views.h"
#include "svg360/eval/report.h"
#include "svg360/pipeline/options.h"

namespace svg360 {

struct Bench3dOptions {
  std::vector<std::string> rows;                 // rows to run; empty = all
  std::vector<std::string> sheet_rows = {"default"};  // rows drawn under the true views in each sheet
  // Where the Markdown report will be written (its sheet links are relative to it; default
  // docs/novel-views.md) and the folder of the per-model sheets (default docs/novel-views; empty = none).
  std::filesystem::path report = "docs/novel-views.md", sheets = "docs/novel-views";
  NovelViewScoreOptions score;
  int threads = 0;  // for every lift (0 = all cores)
  // Every row starts from these options (svg360 bench-3d --base-flags: run flags, e.g. to score a
  // lift parameter on the corpus' train packs before it is fitted). Default: svg360 run's defaults.
  RunOptions base;
  void Check() const;
};

// The ground-truth model folders named by `inputs` (folders with gt.json, or folders of them),
// sorted; InputError when there is none.
std::vector<std::filesystem::path> CollectModelFolders(const std::vector<std::string>& inputs);

// Runs every row on every model; writes the sheets; returns the report and the results.
BenchReport RunBench3d(const std::vector<std::filesystem::path>& model_dirs, const Bench3dOptions& options);

}  // namespace svg360
