// The driver: the stages of `svg360 run`, listed in order in RunStages(); RunPipeline() writes
// what they made into the output folder.
#pragma once

#include <filesystem>
#include <vector>

#include "svg360/pipeline/options.h"

namespace svg360 {

// Seconds per stage. Render and vectorize run fused per view (so the renderer's per-sample
// buffers never pile up): their figures are CPU seconds summed over views, `seconds_views` the
// wall time of that loop.
struct StageTimes {
  double input = 0, lift = 0, render_cpu = 0, vectorize_cpu = 0, views = 0, total = 0;
};

// Everything the stages made for one input.
struct StageResults {
  Drawing drawing;
  LiftReport lift_report;
  Asset3D asset;
  std::vector<ViewAngle> views;
  std::vector<ViewRender> renders;  // per view, without the per-sample buffers
  std::vector<VectorView> vectors;  // refined
  std::vector<RefineStats> refine_stats;
  StageTimes seconds;
  int64_t PathCount() const;
};

// Runs every stage in memory: input → lift → (render → vectorize → refine) per view.
StageResults RunStages(const std::filesystem::path& input, const RunOptions& options);

struct RunSummary {
  int parts = 0, views = 0;
  int64_t triangles = 0, paths = 0;
  StageTimes seconds;
};

// Runs the stages on `input` and writes the output folder `output` atomically.
RunSummary RunPipeline(const std::filesystem::path& input, const std::filesystem::path& output,
                       const RunOptions& options);

// Sets the worker thread count for the whole process (0 = all cores) for the caller's lifetime.
class ThreadScope {
 public:
  explicit ThreadScope(int threads);
  ~ThreadScope();
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace svg360
