#include "svg360/pipeline/pipeline.h"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "svg360/lift/export.h"
#include "svg360/pipeline/viewer.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/progress.h"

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

void WriteJson(const fs::path& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int64_t StageResults::PathCount() const {
  int64_t n = 0;
  for (const VectorView& v : vectors) n += v.PathCount();
  return n;
}

StageResults RunStages(const fs::path& input, const RunOptions& options) {
  options.Check();
  const auto start = Clock::now();
  StageResults r;
  r.views = ParseGrid(options.grid, options.max_views);

  // Stage 1 — input: parse, sanitize, rasterize, parts, part map, palette.
  auto t = Clock::now();
  InputOptions input_options = options.input;
  input_options.max_layer_bytes = options.max_memory / 2;
  r.drawing = LoadDrawing(input, input_options);
  r.seconds.input = Since(t);
  spdlog::info("input: {} parts, {} palette colours, canvas {}x{}", r.drawing.parts.size(), r.drawing.palette.size(),
               r.drawing.size(), r.drawing.size());

  // Stage 2 — lift: layered inflation into a closed, labelled asset, framed for every view.
  t = Clock::now();
  r.asset = InflateDrawing(r.drawing, options.lift, &r.lift_report);
  FitFrame(r.asset, options.frame);
  r.seconds.lift = Since(t);

  // Stages 3-5 per view, in parallel: render, vectorize part by part, refine.
  t = Clock::now();
  const size_t n = r.views.size();
  r.renders.resize(n);
  r.vectors.resize(n);
  r.refine_stats.resize(n);
  std::vector<double> render_seconds(n), vectorize_seconds(n);
  VectorizeOptions vectorize = options.vectorize;
  vectorize.trust_part_colors = options.render.shading == Shading::kFlat;
  {
    Progress progress("render + vectorize + refine: views", static_cast<int>(n));
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      auto tv = Clock::now();
      r.renders[i] = RenderView(r.asset, CameraFor(r.asset, r.views[i]), options.render);
      render_seconds[i] = Since(tv);
      tv = Clock::now();
      r.vectors[i] = VectorizeView(r.renders[i], r.drawing.parts, vectorize);
      r.refine_stats[i] = RefineView(r.vectors[i], r.drawing.palette, options.refine);
      r.renders[i].sample_labels.release();
      vectorize_seconds[i] = Since(tv);
      progress.Tick();
    });
  }
  r.seconds.views = Since(t);
  for (size_t i = 0; i < n; ++i) {
    r.seconds.render_cpu += render_seconds[i];
    r.seconds.vectorize_cpu += vectorize_seconds[i];
  }
  r.seconds.total = Since(start);
  return r;
}

RunSummary RunPipeline(const fs::path& input, const fs::path& output, const RunOptions& options) {
  options.Check();
  ThreadScope threads(options.threads);
  AtomicOutputDir out(output, options.output.force);
  const fs::path debug = options.debug_dir;
  const StageResults r = RunStages(input, options);
  const Drawing& drawing = r.drawing;
  const Asset3D& asset = r.asset;

  // Input stage outputs.
  WritePng(out.path() / "input.png", drawing.raster);
  WritePng(out.path() / "partmap.png", ColorizeLabels(drawing.part_map));
  WriteJson(out.path() / "parts.json", {{"parts", PartsToJson(drawing)}, {"palette", PaletteToJson(drawing)}});
  if (!debug.empty()) {
    WriteInputDebug(drawing, debug / "input");
    WriteJson(debug / "lift.json", r.lift_report.ToJson());
  }
  if (!options.output.export_mesh.empty()) ExportMesh(asset, drawing, options.output.export_mesh);
  if (!options.output.export_gaussians.empty()) ExportGaussiansPly(asset, options.output.export_gaussians);

  // The input as seen in the views' frame: what view (0, 0) reproduces.
  WritePng(out.path() / "reference.png",
           SvgRenderer(drawing.doc, ViewFrameTransform(drawing.canvas, asset)).RenderDocument());

  // Rasters, contact sheet, view SVGs and the manifest.
  std::vector<cv::Mat> view_images;
  std::vector<std::string> captions;
  if (options.output.keep_rasters) fs::create_directories(out.path() / "rasters");
  fs::create_directories(out.path() / "views");
  nlohmann::json manifest_views = nlohmann::json::array();
  std::vector<std::string> view_svgs;
  for (size_t i = 0; i < r.renders.size(); ++i) {
    const ViewRender& render = r.renders[i];
    const std::string stem = ViewStem(int(i), render.view);
    if (options.output.keep_rasters) WritePng(out.path() / "rasters" / (stem + ".png"), render.rgba);
    if (!debug.empty()) {
      fs::create_directories(debug / "render");
      WritePng(debug / "render" / (stem + "_parts.png"), ColorizeLabels(render.labels));
    }
    view_images.push_back(render.rgba);
    char caption[48];
    std::snprintf(caption, sizeof caption, "%d: %+.0f/%+.0f", int(i), render.view.yaw, render.view.pitch);
    captions.push_back(caption);

    const std::string file = "views/" + stem + ".svg";
    view_svgs.push_back(WriteViewSvg(r.vectors[i], drawing.parts));
    std::ofstream(out.path() / file) << view_svgs.back();
    nlohmann::json parts_visible = nlohmann::json::array();
    for (const PartVector& p : r.vectors[i].parts) parts_visible.push_back(drawing.parts[p.label - 1].id);
    nlohmann::json v = {{"index", i},
                        {"yaw", render.view.yaw},
                        {"pitch", render.view.pitch},
                        {"file", file},
                        {"paths", r.vectors[i].PathCount()},
                        {"parts_visible", parts_visible}};
    if (options.output.keep_rasters) v["raster"] = "rasters/" + stem + ".png";
    manifest_views.push_back(v);
  }
  // Contact sheet: each rendered view with the path visualization of its SVG under it.
  std::vector<cv::Mat> outlines(r.vectors.size());
  tbb::parallel_for(size_t(0), r.vectors.size(), [&](size_t i) {
    InputOptions thumb;
    thumb.size = 320;
    const Document doc = ParseSvg(WriteViewSvg(r.vectors[i], drawing.parts, /*outline=*/true), "outline.svg", thumb.load);
    outlines[i] = SvgRenderer(doc, thumb.size).RenderDocument();
  });
  WritePng(out.path() / "contact.png", ContactSheet(view_images, captions, 160, 12, &outlines));

  nlohmann::json manifest_parts = nlohmann::json::array();
  for (const Part& p : drawing.parts) {
    manifest_parts.push_back({{"id", p.id},
                              {"element", PartElementId(p.id)},
                              {"name", p.id},
                              {"tag", p.tag},
                              {"color", ToHex(AlignToPalette(p.color, drawing.palette, options.refine))},
                              {"opacity", p.opacity},
                              {"role", r.lift_report.parts[p.label - 1].role}});
  }
  nlohmann::json grid = nlohmann::json::array();
  for (const ViewAngle& v : r.views) grid.push_back({v.yaw, v.pitch});
  const nlohmann::json manifest = {{"input", input.filename().string()},
             {"size", drawing.size()},
             {"frame",
              {{"mode", ToString(options.frame)}, {"scale", asset.scale}, {"center", {asset.center.x(), asset.center.y()}}}},
             {"grid", grid},
             {"parts", manifest_parts},
             {"palette", PaletteToJson(drawing)},
             {"views", manifest_views}};
  WriteJson(out.path() / "manifest.json", manifest);
  WriteFamilyPages(out.path(), manifest, view_svgs);
  nlohmann::json resolved = options.ToJson();
  resolved["input_file"] = input.string();
  WriteJson(out.path() / "options.json", resolved);
  ThrowIfInterrupted();  // a signal during writing: keep nothing of this run
  out.Commit();

  RunSummary summary;
  summary.parts = static_cast<int>(drawing.parts.size());
  summary.views = static_cast<int>(r.views.size());
  summary.triangles = static_cast<int64_t>(asset.mesh.faces.size());
  summary.paths = r.PathCount();
  summary.seconds = r.seconds;
  return summary;
}

}  // namespace svg360
