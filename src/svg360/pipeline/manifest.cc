#include "svg360/pipeline/manifest.h"

#include "svg360/pipeline/view_canvas.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

// What propagation did, for the manifest: the schedule, each view's memory, the parts it found
// and, since our own asset knows its part ids, how well it did against them.
nlohmann::json SegmentationToJson(const StageResults& r) {
  const FamilySegmentation& f = r.segmentation;
  nlohmann::json memory = nlohmann::json::array();
  for (const auto& m : f.memory) memory.push_back(m);
  int discovered = 0;
  for (const FamilyPart& p : f.parts) discovered += p.input_label == 0;
  nlohmann::json against = nullptr;  // no asset labels to score against
  if (!r.true_labels.empty()) {
    const SegmentationScore score = ScoreSegmentation(f.labels, r.true_labels);
    against = {{"mean_iou", score.mean_iou}, {"mean_view_iou", score.mean_view_iou},
               {"label_consistency", score.label_consistency}, {"true_parts", score.true_parts}};
  }
  return {{"mode", ToString(f.mode)},
          {"read", ToString(f.read)},
          {"schedule", f.schedule},
          {"schedule_length_deg", TourLengthDeg(r.views, f.schedule)},
          {"memory", memory},
          {"parts", f.parts.size()},
          {"discovered_parts", discovered},
          {"merged_parts", f.merged_parts},
          {"against_asset_labels", against}};
}

}  // namespace

// manifest.json: the input, the shared frame, the grid, the part table, the views and what the
// lift (or import) and the propagation decided.
nlohmann::json FamilyManifest(const fs::path& input, const StageResults& r, const RunOptions& options,
                              const nlohmann::json& views) {
  const Drawing& drawing = r.drawing;
  const Asset3D& asset = r.asset;
  nlohmann::json parts = nlohmann::json::array();
  for (const Part& p : r.parts) {
    // A line family's parts are seen as their strokes (the bodies' fills only guide the lift).
    const bool line_part = r.lines.active && p.label <= static_cast<int>(r.lines.parts.size());
    const Rgb color = line_part ? r.lines.parts[p.label - 1].stroke.color : AlignToPalette(p.color, drawing.palette, options.refine);
    parts.push_back({{"id", p.id},
                     {"element", PartElementId(p.id)},
                     {"name", p.name.empty() ? p.id : p.name},
                     {"tag", p.tag},
                     {"color", ToHex(color)},
                     {"opacity", p.opacity},
                     {"role", r.roles[p.label - 1]},
                     {"shape", r.roles[p.label - 1] == "body" ? ToString(r.lift_report.parts[p.label - 1].shape) : "-"}});
    // What the user set for the part's lift (--part-depth, --part-flat), only where set.
    if (r.lifter.kind == LifterKind::kInflate && size_t(p.label) <= r.lift_report.parts.size()) {
      const LiftReport::Entry& lifted = r.lift_report.parts[p.label - 1];
      if (lifted.depth_scale != 1) parts.back()["depth"] = lifted.depth_scale;
      if (lifted.flat) parts.back()["flat"] = true;
    }
  }
  nlohmann::json grid = nlohmann::json::array();
  for (const ViewAngle& v : r.views) grid.push_back({v.yaw, v.pitch});
  const PathFrame user = UserUnitFrame(drawing.canvas, asset);
  const cv::Rect2d input_rect = InputCanvasInView(drawing.doc, drawing.canvas, asset);
  const double side = asset.view_size * user.units_per_pixel;
  nlohmann::json manifest = {{"input", input.filename().string()},
                             {"size", asset.view_size},
                             {"input_size", drawing.size()},
                             {"frame",
                              {{"mode", ToString(options.frame)},
                               {"scale", asset.scale},
                               {"center", {asset.center.x(), asset.center.y()}},
                               {"view_box", {user.origin_x, user.origin_y, side, side}},
                               {"input_rect", {input_rect.x, input_rect.y, input_rect.width, input_rect.height}}}},
                             {"grid", grid},
                             {"lifter", ToString(r.lifter)},
                             {"parts", parts},
                             {"palette", PaletteToJson(drawing)},
                             {"views", views}};
  if (r.lifter.kind == LifterKind::kInflate) {
    manifest["lift"] = {{"shape", ToString(r.lift_report.shape)},
                        {"shape_reason", r.lift_report.shape_reason},
                        {"cues", r.lift_report.cues.ToJson()},
                        {"depth_prior", DepthPriorJson(r.lift_report.depth_prior)}};
    if (options.lift.depth_scale != 1) manifest["lift"]["depth_scale"] = options.lift.depth_scale;
    if (r.lift_report.sealed_crack_pixels > 0) manifest["lift"]["sealed_crack_pixels"] = r.lift_report.sealed_crack_pixels;
  } else {
    manifest["import"] = r.import_report.ToJson();
  }
  if (!r.segmentation.labels.empty()) manifest["segmentation"] = SegmentationToJson(r);
  manifest["style"] = r.lines.active ? "lines" : "fills";
  if (r.lines.active) manifest["lines"] = r.lines.ToJson();
  return manifest;
}

nlohmann::json ReadManifest(const fs::path& folder) {
  const fs::path path = folder / "manifest.json";
  if (!fs::exists(path)) throw InputError(folder.string() + ": no manifest.json (not an svg360 output)");
  try {
    return nlohmann::json::parse(ReadFileLimited(path, size_t{64} << 20));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": not valid JSON (" + e.what() + ")");
  }
}

}  // namespace svg360
