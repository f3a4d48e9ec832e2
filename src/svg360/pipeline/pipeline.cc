#include "svg360/pipeline/pipeline.h"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "svg360/lift/export.h"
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

RunSummary RunPipeline(const fs::path& input, const fs::path& output, const RunOptions& options) {
  options.Check();
  const auto start = Clock::now();
  ThreadScope threads(options.threads);
  const std::vector<ViewAngle> views = ParseGrid(options.grid, options.max_views);
  AtomicOutputDir out(output, options.output.force);
  RunSummary summary;
  const fs::path debug = options.debug_dir;

  // Stage 1 — input: parse, sanitize, rasterize, parts, part map, palette.
  auto t = Clock::now();
  const Drawing drawing = LoadDrawing(input, options.input);
  summary.seconds_input = Since(t);
  spdlog::info("input: {} parts, {} palette colours, canvas {}x{}", drawing.parts.size(), drawing.palette.size(),
               drawing.size(), drawing.size());
  WritePng(out.path() / "input.png", drawing.raster);
  WritePng(out.path() / "partmap.png", ColorizeLabels(drawing.part_map));
  WriteJson(out.path() / "parts.json", {{"parts", PartsToJson(drawing)}, {"palette", PaletteToJson(drawing)}});
  if (!debug.empty()) WriteInputDebug(drawing, debug / "input");

  // Stage 2 — lift: layered inflation into a closed, labelled asset.
  t = Clock::now();
  LiftReport lift_report;
  Asset3D asset = InflateDrawing(drawing, options.lift, &lift_report);
  FitFrame(asset, options.frame);
  summary.seconds_lift = Since(t);
  if (!options.output.export_mesh.empty()) ExportMesh(asset, drawing, options.output.export_mesh);
  if (!options.output.export_gaussians.empty()) ExportGaussiansPly(asset, options.output.export_gaussians);
  if (!debug.empty()) WriteJson(debug / "lift.json", lift_report.ToJson());

  // Stage 3 — render every view of the grid.
  t = Clock::now();
  const std::vector<ViewRender> renders = RenderViews(asset, views, options.render);
  summary.seconds_render = Since(t);
  // The input as seen in the views' frame: what view (0, 0) reproduces.
  const cv::Mat reference = SvgRenderer(drawing.doc, ViewFrameTransform(drawing.canvas, asset)).RenderDocument();
  WritePng(out.path() / "reference.png", reference);
  std::vector<cv::Mat> view_images;
  std::vector<std::string> captions;
  if (options.output.keep_rasters) fs::create_directories(out.path() / "rasters");
  for (size_t i = 0; i < renders.size(); ++i) {
    const std::string stem = ViewStem(int(i), renders[i].view);
    if (options.output.keep_rasters) WritePng(out.path() / "rasters" / (stem + ".png"), renders[i].rgba);
    if (!debug.empty()) {
      fs::create_directories(debug / "render");
      WritePng(debug / "render" / (stem + "_parts.png"), ColorizeLabels(renders[i].labels));
    }
    view_images.push_back(renders[i].rgba);
    char caption[48];
    std::snprintf(caption, sizeof caption, "%d: %+.0f/%+.0f", int(i), renders[i].view.yaw, renders[i].view.pitch);
    captions.push_back(caption);
  }
  WritePng(out.path() / "contact.png", ContactSheet(view_images, captions));

  // Stage 4 — vectorize every view part by part, then refine (palette, micro paths, merges).
  t = Clock::now();
  std::vector<VectorView> vectors(renders.size());
  std::vector<RefineStats> refine_stats(renders.size());
  {
    Progress progress("vectorize + refine: views", static_cast<int>(renders.size()));
    tbb::parallel_for(size_t(0), renders.size(), [&](size_t i) {
      VectorizeOptions vectorize = options.vectorize;
      vectorize.trust_part_colors = options.render.shading == Shading::kFlat;
      vectors[i] = VectorizeView(renders[i], drawing.parts, vectorize);
      refine_stats[i] = RefineView(vectors[i], drawing.palette, options.refine);
      progress.Tick();
    });
  }
  summary.seconds_vectorize = Since(t);

  // Output: views/*.svg and the manifest.
  fs::create_directories(out.path() / "views");
  nlohmann::json manifest_views = nlohmann::json::array();
  for (size_t i = 0; i < vectors.size(); ++i) {
    const std::string stem = ViewStem(int(i), renders[i].view);
    const std::string file = "views/" + stem + ".svg";
    std::ofstream(out.path() / file) << WriteViewSvg(vectors[i], drawing.parts);
    nlohmann::json parts_visible = nlohmann::json::array();
    for (const PartVector& p : vectors[i].parts) parts_visible.push_back(drawing.parts[p.label - 1].id);
    nlohmann::json v = {{"index", i},
                        {"yaw", renders[i].view.yaw},
                        {"pitch", renders[i].view.pitch},
                        {"file", file},
                        {"paths", vectors[i].PathCount()},
                        {"parts_visible", parts_visible}};
    if (options.output.keep_rasters) v["raster"] = "rasters/" + stem + ".png";
    manifest_views.push_back(v);
    summary.paths += vectors[i].PathCount();
  }
  nlohmann::json manifest_parts = nlohmann::json::array();
  for (const Part& p : drawing.parts) {
    manifest_parts.push_back({{"id", p.id},
                              {"element", PartElementId(p.id)},
                              {"name", p.id},
                              {"tag", p.tag},
                              {"color", ToHex(AlignToPalette(p.color, drawing.palette, options.refine))},
                              {"opacity", p.opacity},
                              {"role", lift_report.parts[p.label - 1].role}});
  }
  nlohmann::json grid = nlohmann::json::array();
  for (const ViewAngle& v : views) grid.push_back({v.yaw, v.pitch});
  WriteJson(out.path() / "manifest.json", {{"input", input.filename().string()},
                                           {"size", drawing.size()},
                                           {"frame", {{"mode", ToString(options.frame)}, {"scale", asset.scale},
                                                      {"center", {asset.center.x(), asset.center.y()}}}},
                                           {"grid", grid},
                                           {"parts", manifest_parts},
                                           {"palette", PaletteToJson(drawing)},
                                           {"views", manifest_views}});

  nlohmann::json resolved = options.ToJson();
  resolved["input_file"] = input.string();
  WriteJson(out.path() / "options.json", resolved);
  out.Commit();

  summary.parts = static_cast<int>(drawing.parts.size());
  summary.views = static_cast<int>(views.size());
  summary.triangles = static_cast<int64_t>(asset.mesh.faces.size());
  summary.seconds = Since(start);
  return summary;
}

}  // namespace svg360
