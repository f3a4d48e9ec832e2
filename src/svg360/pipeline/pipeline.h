// The driver: the stages of `svg360 run`, listed in order in RunStages(); RunPipeline() writes
// what they made into the output folder.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "svg360/pipeline/options.h"

namespace svg360 {

// Seconds per stage. Render and vectorize run fused per view (so the renderer's per-sample
// buffers never pile up): their figures are CPU seconds summed over views, `seconds_views` the
// wall time of that loop.
struct StageTimes {
  double input = 0, lift = 0, render_cpu = 0, vectorize_cpu = 0, views = 0, total = 0;
  double segment = 0;  // wall seconds of propagation (0 with --segmentation labels)
  double write = 0;    // wall seconds of writing the family's other files after the views (run only)
};

// Everything the stages made for one input.
struct StageResults {
  // The input; on the line path, solidified (lines.h): bodies and strokes as filled parts.
  Drawing drawing;
  LineDrawing lines;  // lines.active on the line path
  LifterSpec lifter;
  LiftReport lift_report;      // the built-in lifter
  ImportReport import_report;  // ply:, mesh: and views: lifters
  Asset3D asset;               // for views:, only the frame (size, scale, centres)
  bool views_have_depth = true;
  std::vector<ViewAngle> views;
  // Per view, without the per-sample buffers; labels as vectorized. With a ViewStream that does
  // not keep renders, only each view's angle is left once the view is done.
  std::vector<ViewRender> renders;
  std::vector<cv::Mat> thumbnails;  // per view, its RGBA at ContactThumbPx(views) px (contact sheet)
  // The family's part table (the input's parts, plus those propagation discovered) and each
  // part's lift role ("discovered" for new ones).
  std::vector<Part> parts;
  std::vector<std::string> roles;
  // With a propagating --segmentation: what it did, and the asset's own part ids per view (the
  // ground truth it never saw).
  FamilySegmentation segmentation;
  std::vector<cv::Mat> true_labels;
  std::vector<VectorView> vectors;  // refined
  std::vector<RefineStats> refine_stats;
  StageTimes seconds;
  // The options as they ran (options.json): every choice the stages resolved is written in,
  // segment.mode (labels -> spatial for an unlabelled asset) and segment.read (the read the
  // propagation used), render.splat_filter (auto -> the filter a Gaussian asset was splatted
  // with), and for views: the folder's grid and raster size. Choices the manifest reports with
  // their reasons (lines.style, lift.shape) stay as asked.
  RunOptions ran;
  int64_t PathCount() const;
};

// Propagation inputs for rendered views: colours, depth and cameras (never the part ids).
std::vector<SegmentView> SegmentViewsFor(const Asset3D& asset, const std::vector<ViewRender>& renders);
// View 0's key frame: the input's own parts resampled into view 0, the part table they index
// and the input's layers in view 0's pixels (for the key-view prior); a colour segmentation
// (AutoSegment, empty table, no layers) where the parts cover < 90 % of the drawing.
struct KeyFrame {
  cv::Mat labels;
  std::vector<FamilyPart> parts;
  std::vector<KeyLayer> layers;
};
KeyFrame KeyFrameFor(const Drawing& drawing, const Asset3D& asset, const cv::Mat& view0_rgba, const SegmentOptions& options);

// The contact sheet's thumbnail side for a grid of `views`: 160 px, 64 px past 204 views (the
// sheet of 816 views at 160 px would be 180 MB).
int ContactThumbPx(size_t views);

// What the per-view loop hands on as each view is done, so a family is streamed to disk rather
// than held (issue 20: memory must not grow with the grid). `on_view` runs on worker threads,
// once per view, after vectorize and refine, while r.renders[i] still holds the full render and
// r.vectors[i] the refined paths; then, unless `keep_renders`, r.renders[i] drops its images.
// With a propagating --segmentation every view is rendered before any is vectorized anyway.
struct ViewStream {
  std::function<void(size_t view, const StageResults& r)> on_view;
  bool keep_renders = true;
};

// Runs every stage in memory: input → lift → (render → vectorize → refine) per view.
StageResults RunStages(const std::filesystem::path& input, const RunOptions& options, const ViewStream& stream = {});

// Stages 1-2 alone: the input and the lifted asset framed for the grid (r.drawing, r.asset,
// r.views; for views:, r.renders too). For `svg360 bench-splat`.
StageResults RunInputAndLift(const std::filesystem::path& input, const RunOptions& options);

// Stages 1-2 and the rendered views alone, without part ids or tracing (what the lift makes, for
// `svg360 bench-3d` and `svg360 ablation`): r.renders hold every view's RGBA, labels and depth;
// r.vectors stay empty.
StageResults RunLiftAndRender(const std::filesystem::path& input, const RunOptions& options);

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
