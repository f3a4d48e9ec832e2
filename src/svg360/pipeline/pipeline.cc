#include "svg360/pipeline/pipeline.h"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <set>
#include <fstream>
#include <mutex>
#include <thread>

#include "svg360/pipeline/family_files.h"
#include "svg360/pipeline/sprites.h"
#include "svg360/pipeline/view_canvas.h"
#include "svg360/pipeline/viewer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/progress.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

struct ThreadScope::Impl {
  tbb::global_control control;
  explicit Impl(int threads)
      : control(tbb::global_control::max_allowed_parallelism,
                threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency())) {}
};
ThreadScope::ThreadScope(int threads) : impl_(new Impl(threads)) {}
ThreadScope::~ThreadScope() { delete impl_; }

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Stages 4-5 of one view: part-wise tracing and refinement, or on the line path its line icon
// (stroked centre lines need no refinement: their colours are the input's strokes).
void VectorizeAndRefine(StageResults& r, size_t i, const RunOptions& options, const VectorizeOptions& vectorize) {
  if (r.lines.active) {
    r.vectors[i] = TraceLineView(r.renders[i], r.lines, options.lines, vectorize.frame, r.asset.scale);
    r.refine_stats[i] = {};
    return;
  }
  r.vectors[i] = VectorizeView(r.renders[i], r.parts, vectorize);
  r.refine_stats[i] = RefineView(r.vectors[i], r.drawing.palette, options.refine);
}

// A view is done: its thumbnail, the stream's turn, then (unless kept) its images go.
void FinishView(StageResults& r, size_t i, const ViewStream& stream) {
  const int thumb = ContactThumbPx(r.views.size());
  const cv::Mat& rgba = r.renders[i].rgba;
  if (rgba.cols >= thumb && rgba.rows >= thumb) r.thumbnails[i] = ShrinkByArea(rgba, cv::Size(thumb, thumb));
  else cv::resize(rgba, r.thumbnails[i], cv::Size(thumb, thumb), 0, 0, cv::INTER_AREA);  // views smaller than it
  if (stream.on_view) stream.on_view(i, r);
  if (stream.keep_renders) return;
  ViewRender& v = r.renders[i];
  v.rgba.release();
  v.labels.release();
  v.depth.release();
  v.sample_labels.release();
  v.under_labels.release();
}

void ResizeViewResults(StageResults& r) {
  const size_t n = r.views.size();
  r.renders.resize(n);
  r.thumbnails.resize(n);
  r.vectors.resize(n);
  r.refine_stats.resize(n);
}

// Stages 3-5 per view, in parallel: render, vectorize part by part, refine.
void RenderAndVectorize(StageResults& r, const RunOptions& options, const VectorizeOptions& vectorize,
                        const ViewStream& stream) {
  const auto t = Clock::now();
  const size_t n = r.views.size();
  ResizeViewResults(r);
  std::vector<double> render_seconds(n), vectorize_seconds(n);
  const FaceTexels texels = SolidFaceTexels(r.asset);
  // See-through decals: a second render of each view's part ids with them taken away.
  const bool see_through = HasSeeThroughParts(r.asset);
  const Asset3D under = see_through ? UnderSeeThroughParts(r.asset) : Asset3D{};
  const FaceTexels under_texels = see_through ? SolidFaceTexels(under) : FaceTexels{};
  {
    Progress progress("render + vectorize + refine: views", static_cast<int>(n));
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      auto tv = Clock::now();
      const Camera camera = CameraFor(r.asset, r.views[i]);
      r.renders[i] = RenderView(r.asset, camera, options.render, &texels);
      if (see_through) {
        ViewRender beneath = RenderView(under, camera, options.render, &under_texels);
        r.renders[i].under_labels = beneath.labels;
        r.renders[i].under_sample_labels = beneath.sample_labels;
      }
      render_seconds[i] = Since(tv);
      tv = Clock::now();
      VectorizeAndRefine(r, i, options, vectorize);
      r.renders[i].sample_labels.release();
      r.renders[i].under_sample_labels.release();
      vectorize_seconds[i] = Since(tv);
      FinishView(r, i, stream);
      progress.Tick();
    });
  }
  r.seconds.views = Since(t);
  for (size_t i = 0; i < n; ++i) {
    r.seconds.render_cpu += render_seconds[i];
    r.seconds.vectorize_cpu += vectorize_seconds[i];
  }
}


// A part id not used by the input: "n001", "n002", ...
std::string DiscoveredPartId(const std::set<std::string>& taken, int& counter) {
  std::string id;
  do {
    char buffer[16];
    std::snprintf(buffer, sizeof buffer, "n%03d", ++counter);
    id = buffer;
  } while (taken.count(id));
  return id;
}

// Per-sample labels for tracing from a view's pixel labels: every covered sample takes its
// pixel's label (or, on silhouette pixels the labels leave empty, the nearest label).
cv::Mat SampleLabelsFrom(const cv::Mat& labels, const cv::Mat& coverage) {
  cv::Mat filled = labels.clone();
  cv::Mat any_coverage;
  cv::resize(coverage, any_coverage, labels.size(), 0, 0, cv::INTER_AREA);
  FillFromNearest(filled, any_coverage > 0);
  cv::Mat samples;
  cv::resize(filled, samples, coverage.size(), 0, 0, cv::INTER_NEAREST);
  samples.setTo(0, coverage == 0);
  return samples;
}

// The same stages when part ids are not taken from the asset: render every view (keeping only
// colours, depth and per-sample coverage), propagate part ids from view 0 (SVG360 §3.2), then
// vectorize and refine every view with the propagated ids.
void PropagateAndVectorize(StageResults& r, const RunOptions& options, VectorizeOptions vectorize,
                           const ViewStream& stream) {
  auto t = Clock::now();
  const size_t n = r.views.size();
  ResizeViewResults(r);
  std::vector<cv::Mat> coverage(n);
  std::vector<double> render_seconds(n), vectorize_seconds(n);
  if (r.lifter.kind == LifterKind::kViews) {
    // Nothing to render: the imported views, their coverage at pixel resolution.
    for (size_t i = 0; i < n; ++i) coverage[i] = r.renders[i].labels != 0;
  } else {
    const FaceTexels texels = SolidFaceTexels(r.asset);
    Progress progress("render: views", static_cast<int>(n));
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      const auto tv = Clock::now();
      r.renders[i] = RenderView(r.asset, CameraFor(r.asset, r.views[i]), options.render, &texels);
      coverage[i] = r.renders[i].sample_labels != 0;
      r.renders[i].sample_labels.release();
      render_seconds[i] = Since(tv);
      progress.Tick();
    });
  }
  const double render_wall = Since(t);

  // Propagation sees colours, depth and cameras; the rendered part ids stay aside as the truth
  // (when the asset has any).
  t = Clock::now();
  std::vector<SegmentView> segment_views = SegmentViewsFor(r.asset, r.renders);
  if (!r.views_have_depth)
    for (SegmentView& v : segment_views) v.depth.release();
  if (r.asset.has_labels)
    for (const ViewRender& render : r.renders) r.true_labels.push_back(render.labels);
  const KeyFrame key = KeyFrameFor(r.drawing, r.asset, r.renders[0].rgba, options.segment);
  r.segmentation = SegmentFamily(segment_views, key.labels, key.parts, options.segment, key.layers);
  r.seconds.segment = Since(t);

  // The family's part table: input parts keep their ids; discovered ones get new ids and have
  // their colours measured (traced as colour layers, not trusted as one fill).
  std::set<std::string> taken;
  for (const Part& p : r.drawing.parts) taken.insert(p.id);
  int counter = 0;
  std::vector<Part> parts;
  std::vector<std::string> roles;
  for (const FamilyPart& f : r.segmentation.parts) {
    Part part;
    std::string role = "discovered";
    if (f.input_label > 0) {
      part = r.drawing.parts[f.input_label - 1];
      role = r.roles[f.input_label - 1];
    } else {
      part.id = options.segment.mode == SegmentationMode::kNone ? "body" : DiscoveredPartId(taken, counter);
      part.name = part.id;
      part.tag = "g";
      part.color = f.color;
      part.fill.kind = Paint::Kind::kNone;
      part.paint_order = int(r.drawing.parts.size()) + f.label;
    }
    part.label = f.label;
    parts.push_back(part);
    roles.push_back(role);
  }
  r.parts = parts;
  r.roles = roles;
  if (options.segment.mode == SegmentationMode::kNone) vectorize.max_layers = 16;  // colour only

  t = Clock::now();
  {
    Progress progress("vectorize + refine: views", static_cast<int>(n));
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      const auto tv = Clock::now();
      ViewRender& view = r.renders[i];
      view.labels = r.segmentation.labels[i];
      view.sample_labels = SampleLabelsFrom(view.labels, coverage[i]);
      VectorizeAndRefine(r, i, options, vectorize);
      view.sample_labels.release();
      coverage[i].release();
      vectorize_seconds[i] = Since(tv);
      FinishView(r, i, stream);
      progress.Tick();
    });
  }
  r.seconds.views = render_wall + Since(t);
  for (size_t i = 0; i < n; ++i) {
    r.seconds.render_cpu += render_seconds[i];
    r.seconds.vectorize_cpu += vectorize_seconds[i];
  }
}

}  // namespace

std::vector<SegmentView> SegmentViewsFor(const Asset3D& asset, const std::vector<ViewRender>& renders) {
  std::vector<SegmentView> views(renders.size());
  for (size_t i = 0; i < renders.size(); ++i) {
    views[i].view = renders[i].view;
    views[i].camera = CameraFor(asset, renders[i].view);
    views[i].rgba = renders[i].rgba;
    views[i].depth = renders[i].depth;
  }
  return views;
}

KeyFrame KeyFrameFor(const Drawing& drawing, const Asset3D& asset, const cv::Mat& view0_rgba, const SegmentOptions& options) {
  // view pixel = center + k (input pixel - input_center), as ViewFrameTransform.
  const double k = asset.scale / asset.size;
  const cv::Point2d offset(asset.center.x() - k * asset.input_center.x(), asset.center.y() - k * asset.input_center.y());
  std::vector<FamilyPart> parts;
  for (const Part& p : drawing.parts) parts.push_back({p.label, p.label, p.color, -1});
  const double covered = double(cv::countNonZero(cv::Mat(drawing.part_map != 0))) /
                         std::max(1, cv::countNonZero(Foreground(drawing.raster)));
  if (parts.empty() || covered < 0.9) {
    spdlog::warn("input parts cover {:.0f} % of the drawing: key frame from colour segmentation", 100 * covered);
    return {AutoSegment(view0_rgba, options), {}, {}};
  }
  std::vector<std::pair<cv::Rect, cv::Mat>> layers;
  for (const Layer& layer : drawing.layers) layers.push_back({layer.roi, layer.rgba});
  return {KeyFrameFromParts(drawing.part_map, k, offset, view0_rgba), parts,
          KeyLayersFromInput(layers, k, offset, view0_rgba.size())};
}

int64_t StageResults::PathCount() const {
  int64_t n = 0;
  for (const VectorView& v : vectors) n += v.PathCount();
  return n;
}

namespace {

// Stages 1 and 2 of every run: the input (parse, sanitize, rasterize, parts, palette) and the
// lift (layered inflation, or an imported asset aligned with the input), framed for every view.
// For views:, the imported renders land in r.renders.
void InputAndLift(StageResults& r, const fs::path& input, const RunOptions& options) {
  r.views = ParseGrid(options.grid, options.max_views);
  r.lifter = ParseLifter(options.lifter);
  if (r.lifter.kind != LifterKind::kInflate && !options.output.export_mesh.empty()) {
    throw InputError("--export-mesh: only the built-in lifter's asset can be exported (--lifter " + ToString(r.lifter) + ")");
  }
  if (r.lifter.kind != LifterKind::kInflate && !options.output.export_gaussians.empty()) {
    throw InputError("--export-gaussians: only the built-in lifter's asset can be exported (--lifter " + ToString(r.lifter) + ")");
  }
  r.ran = options;
  InputOptions input_options = options.input;
  ImportedViews imported_views;
  auto t = Clock::now();
  if (r.lifter.kind == LifterKind::kViews) {
    // The views set the grid and the raster size.
    imported_views = ReadViewsFolder(r.lifter.path);
    if (options.grid != "default") spdlog::warn("--grid is ignored: {}'s cameras.json sets the views", r.lifter.path.string());
    r.views = imported_views.views;
    r.views_have_depth = imported_views.has_depth;
    input_options.size = imported_views.size;
    r.ran.input.size = imported_views.size;
    r.ran.grid = GridSpec(r.views);
  }

  // Stage 1 — input: parse, sanitize, rasterize, parts, part map, palette.
  input_options.max_layer_bytes = options.max_memory / 2;
  r.drawing = LoadDrawing(input, input_options);
  if (r.drawing.ForegroundPixels() == 0) {
    throw InputError(input.string() + ": nothing is drawn (no visible pixel at " + std::to_string(r.drawing.size()) +
                     " px), so there is nothing to lift");
  }
  if (UsesLinePath(r.drawing, options.lines)) r.lines = SolidifyLines(r.drawing, options.lines);
  r.seconds.input = Since(t);
  spdlog::info("input: {} parts, {} palette colours, canvas {}x{}", r.drawing.parts.size(), r.drawing.palette.size(),
               r.drawing.size(), r.drawing.size());

  // Stage 2 — lift: layered inflation into a closed, labelled asset (or an imported asset,
  // aligned with the input), framed for every view.
  t = Clock::now();
  r.parts = r.drawing.parts;
  if (r.lifter.kind == LifterKind::kInflate) {
    r.asset = InflateDrawing(r.drawing, options.lift, &r.lift_report);
    FitFrame(r.asset, options.frame, r.views);
    for (const LiftReport::Entry& p : r.lift_report.parts) r.roles.push_back(p.role);
  } else {
    if (r.lifter.kind == LifterKind::kViews) {
      r.asset = ViewsFrame(imported_views, r.drawing, &r.import_report.alignment);
      r.import_report.lifter = r.lifter;
      r.import_report.kind = "views";
      r.import_report.labels_reason = "rendered views carry no part ids";
      // Depth PNGs hold pixels; our cameras measure depth in object units.
      for (ViewRender& v : imported_views.renders) v.depth /= r.asset.scale;
      r.renders = std::move(imported_views.renders);
    } else {
      r.asset = ImportAsset(r.lifter, r.drawing, options.import, &r.import_report);
      FitFrame(r.asset, options.frame, r.views);
    }
    r.roles.assign(r.parts.size(), "imported");
  }
  if (r.asset.view_size != r.asset.size) {
    spdlog::info("frame: the canvas grows from {} to {} px so that no view is clipped", r.asset.size, r.asset.view_size);
    options.CheckMemory(static_cast<int>(r.views.size()), r.asset.view_size);
  }
  r.seconds.lift = Since(t);
}

// --splat-filter auto: antialiased for our own exports (thin discs seen edge-on), the reference
// filter for other Gaussian files; a mesh is not splatted, so its filter stays as asked.
SplatFilter ResolvedSplatFilter(const StageResults& r, SplatFilter chosen) {
  if (chosen != SplatFilter::kAuto || !IsGaussianAsset(r.asset)) return chosen;
  return r.import_report.ply.written_by_svg360 ? SplatFilter::kAntialiased : SplatFilter::kReference;
}

}  // namespace

StageResults RunInputAndLift(const fs::path& input, const RunOptions& options) {
  options.Check();
  StageResults r;
  InputAndLift(r, input, options);
  return r;
}

StageResults RunLiftAndRender(const fs::path& input, const RunOptions& options) {
  options.Check();
  const auto start = Clock::now();
  StageResults r;
  InputAndLift(r, input, options);
  if (r.lifter.kind != LifterKind::kViews) {
    RenderOptions render = options.render;
    render.keep_samples = false;
    render.splat_filter = ResolvedSplatFilter(r, options.render.splat_filter);
    const auto t = Clock::now();
    r.renders = RenderViews(r.asset, r.views, render);
    r.seconds.views = Since(t);
  }
  r.seconds.total = Since(start);
  return r;
}

int ContactThumbPx(size_t views) { return views <= 204 ? 160 : 64; }

StageResults RunStages(const fs::path& input, const RunOptions& options, const ViewStream& stream) {
  options.Check();
  const auto start = Clock::now();
  StageResults r;
  InputAndLift(r, input, options);

  RunOptions& resolved = r.ran;
  resolved.render.splat_filter = ResolvedSplatFilter(r, options.render.splat_filter);
  if (resolved.segment.mode == SegmentationMode::kLabels && !r.asset.has_labels) {
    const std::string& why = r.import_report.labels_reason;
    if (options.segmentation_chosen) {
      throw InputError("--segmentation labels: " + ToString(r.lifter) + " carries no part labels (" + why +
                       "); use --segmentation spatial");
    }
    spdlog::info("segment: the asset carries no part labels ({}): propagating them (--segmentation spatial)", why);
    resolved.segment.mode = SegmentationMode::kSpatial;
  }
  VectorizeOptions vectorize = options.vectorize;
  vectorize.frame = UserUnitFrame(r.drawing.canvas, r.asset);
  vectorize.trust_part_colors = options.render.shading == Shading::kFlat;
  if (resolved.segment.mode == SegmentationMode::kLabels) {
    RenderAndVectorize(r, resolved, vectorize, stream);
  } else {
    PropagateAndVectorize(r, resolved, vectorize, stream);
    resolved.segment.read = r.segmentation.read;
  }
  r.seconds.total = Since(start);
  return r;
}

namespace {


}  // namespace

RunSummary RunPipeline(const fs::path& input, const fs::path& output, const RunOptions& options) {
  options.Check();
  ThreadScope threads(options.threads);
  AtomicOutputDir out(output, options.output.force);
  // Views go to disk as they are done; only the exports need every render at the end.
  MakeViewFolders(out.path(), options);
  std::vector<std::string> svgs;
  SvgSize svg_size;
  // The grid and the frame are known once the first view streams in (views: sets the grid).
  std::once_flag sized;
  ViewStream stream;
  const OutputOptions& o = options.output;
  stream.keep_renders = !o.export_views.empty() || !o.export_sprites.empty() || !o.export_gif.empty() || !o.export_webp.empty();  // Lottie needs only the paths
  stream.on_view = [&](size_t i, const StageResults& r) {
    std::call_once(sized, [&] {
      svgs.resize(r.views.size());
      svg_size = GrownSvgSize(r.drawing.doc, UserUnitFrame(r.drawing.canvas, r.asset), r.asset.view_size);
    });
    svgs[i] = WriteOneView(out.path(), r, i, svg_size, options);
  };
  const StageResults r = RunStages(input, options, stream);

  const auto write_start = Clock::now();
  WriteExports(r, input, options.output);
  const ViewFiles views = ListViewFiles(r, options, std::move(svgs));
  WriteFamilyFiles(out.path(), input, r, options, views);
  ThrowIfInterrupted();  // a signal during writing: keep nothing of this run
  out.Commit();

  RunSummary summary;
  summary.parts = static_cast<int>(r.parts.size());
  summary.views = static_cast<int>(r.views.size());
  summary.triangles = static_cast<int64_t>(r.asset.mesh.faces.size());
  summary.paths = r.PathCount();
  summary.seconds = r.seconds;
  summary.seconds.write = Since(write_start);
  return summary;
}

}  // namespace svg360
