#include "svg360/pipeline/family_files.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "svg360/lift/export.h"
#include "svg360/pipeline/animation.h"
#include "svg360/pipeline/lottie.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/pipeline/sprites.h"
#include "svg360/pipeline/view_canvas.h"
#include "svg360/pipeline/viewer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

void WriteJson(const fs::path& path, const nlohmann::json& j) { WriteFile(path, j.dump(2) + "\n"); }

namespace {

// The input stage's files (input.png, partmap.png, parts.json) and, with --debug-dir, its dump
// and the lift's (or import's) report.
void WriteInputFiles(const fs::path& out, const StageResults& r, const fs::path& debug) {
  WritePng(out / "input.png", r.lines.active ? r.lines.input_raster : r.drawing.raster);
  WritePng(out / "partmap.png", ColorizeLabels(r.drawing.part_map));
  WriteJson(out / "parts.json", {{"parts", PartsToJson(r.drawing)}, {"palette", PaletteToJson(r.drawing)}});
  if (debug.empty()) return;
  WriteInputDebug(r.drawing, debug / "input");
  if (r.lifter.kind == LifterKind::kInflate) WriteJson(debug / "lift.json", r.lift_report.ToJson());
  else WriteJson(debug / "import.json", r.import_report.ToJson());
}

// --debug-dir: propagated part ids (top) over the asset's own ones (below), same colours for
// the same id where propagation kept the input's ids.
void WriteSegmentSheet(const fs::path& debug, const StageResults& r, const std::vector<std::string>& captions) {
  if (debug.empty() || r.true_labels.empty()) return;
  std::vector<cv::Mat> predicted, truth;
  auto rgba = [](const cv::Mat& labels) {
    cv::Mat out;
    cv::cvtColor(ColorizeLabels(labels), out, cv::COLOR_RGB2RGBA);
    return out;
  };
  for (size_t i = 0; i < r.renders.size(); ++i) {
    predicted.push_back(rgba(r.segmentation.labels[i]));
    truth.push_back(rgba(r.true_labels[i]));
  }
  WritePng(debug / "segment_contact.png", ContactSheet(predicted, captions, 160, 12, &truth));
}

// contact.png: each rendered view with the path visualization of its SVG under it. A line
// family shows its stroked SVGs on top (the rendered solid bodies are only what they were
// traced from).
void WriteContactSheet(const fs::path& out, const StageResults& r, const std::vector<std::string>& captions) {
  const int thumb = ContactThumbPx(r.vectors.size());
  std::vector<cv::Mat> views(r.vectors.size()), outlines(r.vectors.size());
  tbb::parallel_for(size_t(0), r.vectors.size(), [&](size_t i) {
    InputOptions load;
    // Drawn at the thumbnail's size: cairo's coverage antialiasing does what a 2x render shrunk
    // by area did, at a quarter of the pixels.
    load.size = thumb;
    const auto render_thumb = [&](const std::string& svg) {
      return SvgRenderer(ParseSvg(svg, "view.svg", load.load), load.size).RenderDocument();
    };
    outlines[i] = render_thumb(WriteViewSvg(r.vectors[i], r.parts, {}, /*outline=*/true));
    views[i] = r.lines.active ? render_thumb(WriteViewSvg(r.vectors[i], r.parts)) : r.thumbnails[i];
  });
  WritePng(out / "contact.png", ContactSheet(views, captions, thumb, 12, &outlines));
}

}  // namespace

void WriteExports(const StageResults& r, const fs::path& input, const OutputOptions& output) {
  if (!output.export_mesh.empty()) ExportMesh(r.asset, r.drawing, output.export_mesh);
  if (!output.export_gaussians.empty()) ExportGaussiansPly(r.asset, output.export_gaussians, output.export_gaussians_count);
  if (!output.export_views.empty()) WriteViewsFolder(output.export_views, r.renders, r.asset.scale, r.asset.center);
  if (!output.export_sprites.empty()) {
    const fs::path& png = output.export_sprites;
    WriteSpriteSheet(png, PackSpriteSheet(RingFrames(r.renders, output.sprite_pitch, "--sprite-pitch"), png.filename().string(), "turntable"));
  }
  if (!output.export_gif.empty()) {
    WriteAnimatedGif(output.export_gif, RingFrames(r.renders, output.animation_pitch, "--animation-pitch"), output.animation);
  }
  if (!output.export_webp.empty()) {
    WriteAnimatedWebp(output.export_webp, RingFrames(r.renders, output.animation_pitch, "--animation-pitch"), output.animation);
  }
  if (!output.export_lottie.empty()) {
    std::vector<const VectorView*> ring;
    for (size_t i : RingViews(r.views, output.lottie_pitch, "--lottie-pitch")) ring.push_back(&r.vectors[i]);
    WriteLottie(output.export_lottie, LottieAnimation(ring, r.parts, input.stem().string(), output.lottie));
  }
}

void MakeViewFolders(const fs::path& out, const RunOptions& options) {
  fs::create_directories(out / "views");
  if (options.output.keep_rasters) fs::create_directories(out / "rasters");
  if (!options.debug_dir.empty()) fs::create_directories(options.debug_dir / "render");
}

std::string WriteOneView(const fs::path& out, const StageResults& r, size_t i, const SvgSize& svg_size,
                         const RunOptions& options) {
  const fs::path& debug = options.debug_dir;
  const ViewRender& render = r.renders[i];
  const std::string stem = ViewStem(int(i), render.view);
  if (options.output.keep_rasters) WritePng(out / "rasters" / (stem + ".png"), render.rgba);
  if (!debug.empty()) {
    WritePng(debug / "render" / (stem + "_parts.png"), ColorizeLabels(render.labels));
    WritePng(debug / "render" / (stem + "_part_ids.png"), render.labels);  // 16-bit ids
    if (!r.true_labels.empty()) {
      WritePng(debug / "render" / (stem + "_asset_parts.png"), ColorizeLabels(r.true_labels[i]));
      WritePng(debug / "render" / (stem + "_asset_part_ids.png"), r.true_labels[i]);  // 16-bit ids
    }
  }
  std::string svg = WriteViewSvg(r.vectors[i], r.parts, svg_size);
  WriteFile(out / "views" / (stem + ".svg"), svg);
  return svg;
}

ViewFiles ListViewFiles(const StageResults& r, const RunOptions& options, std::vector<std::string> svgs) {
  ViewFiles files;
  files.svgs = std::move(svgs);
  for (size_t i = 0; i < r.renders.size(); ++i) {
    const ViewAngle& view = r.renders[i].view;
    const std::string stem = ViewStem(int(i), view);
    char caption[48];
    std::snprintf(caption, sizeof caption, "%d: %+.0f/%+.0f", int(i), view.yaw, view.pitch);
    files.captions.push_back(caption);
    nlohmann::json parts_visible = nlohmann::json::array();
    for (const PartVector& p : r.vectors[i].parts) parts_visible.push_back(r.parts[p.label - 1].id);
    nlohmann::json v = {{"index", i},
                        {"yaw", view.yaw},
                        {"pitch", view.pitch},
                        {"file", "views/" + stem + ".svg"},
                        {"paths", r.vectors[i].PathCount()},
                        {"parts_visible", parts_visible}};
    if (options.output.keep_rasters) v["raster"] = "rasters/" + stem + ".png";
    files.manifest.push_back(v);
  }
  return files;
}

void WriteFamilyFiles(const fs::path& out, const fs::path& input, const StageResults& r, const RunOptions& options,
                      const ViewFiles& views) {
  tbb::task_group writers;
  writers.run([&] {
    // The input as seen in the views' frame: what view (0, 0) reproduces.
    WritePng(out / "reference.png", SvgRenderer(r.drawing.doc, ViewFrameTransform(r.drawing.canvas, r.asset)).RenderDocument());
  });
  writers.run([&] {
    WriteSegmentSheet(options.debug_dir, r, views.captions);
    WriteContactSheet(out, r, views.captions);
  });
  writers.run([&] {
    WriteInputFiles(out, r, options.debug_dir);  // index.html embeds input.png
    const nlohmann::json manifest = FamilyManifest(input, r, options, views.manifest);
    WriteJson(out / "manifest.json", manifest);
    WriteFamilyPages(out, manifest, views.svgs);
    nlohmann::json ran = r.ran.ToJson();
    ran["input_file"] = input.string();
    WriteJson(out / "options.json", ran);
    // The input itself, so `svg360 edit --depth/--shape/--flat` can lift it again.
    fs::create_directories(out / "source");
    WriteFile(out / "source" / input.filename(), r.drawing.doc.text);
  });
  writers.wait();  // rethrows the first writer's error
}

}  // namespace svg360
