#include "svg360/pipeline/options.h"

#include <algorithm>
#include <cmath>

#include "svg360/util/error.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

size_t RunOptions::PlannedViewBytes(int views, int workers, int view_size) const {
  const size_t size = static_cast<size_t>(view_size), n = size * render.supersample;
  // Per worker: depth + face index for the opaque and the see-through pass, per-sample labels,
  // plus the tracing masks (about one more byte per sample). Per view kept: RGBA, labels, depth.
  const size_t per_worker = n * n * (4 + 4 + 4 + 4 + 2 + 1);
  // Propagation keeps every view's per-sample coverage and label map until all are segmented.
  const size_t per_view = size * size * (4 + 2 + 4) +
                          (segment.mode == SegmentationMode::kLabels ? 0 : n * n + size * size * 2);
  return per_worker * static_cast<size_t>(std::max(1, workers)) + per_view * static_cast<size_t>(views);
}

void RunOptions::CheckMemory(int views, int view_size) const {
  const size_t planned = PlannedViewBytes(views, threads > 0 ? threads : 2, view_size);
  if (planned > max_memory) {
    throw InputError("--max-memory: " + std::to_string(views) + " views at " + std::to_string(view_size) +
                     " px need about " + std::to_string(planned >> 20) + " MiB, over the limit of " +
                     std::to_string(max_memory >> 20) + " MiB");
  }
}

namespace {

// An export of one pitch ring (--export-sprites, -gif, -webp, -lottie): the file's extension and
// a ring at its pitch. A views: folder brings its own cameras; its ring is checked when they are
// read.
struct RingExport {
  const std::filesystem::path& file;
  const char* extension;
  const char* flag;
  double pitch;
  const char* pitch_flag;
};
void CheckRingExport(const RingExport& e, const std::vector<ViewAngle>& views, const std::string& lifter) {
  if (e.file.empty()) return;
  CheckOption(e.file.extension() == e.extension, e.flag, std::string("must name a ") + e.extension + " file");
  CheckOption(std::abs(e.pitch) <= 90, e.pitch_flag, "must be -90 to 90 degrees");
  const bool in_grid = std::any_of(views.begin(), views.end(), [&](const ViewAngle& v) { return std::abs(v.pitch - e.pitch) < 1e-9; });
  if (ParseLifter(lifter).kind != LifterKind::kViews) {
    CheckOption(in_grid, e.pitch_flag, "the grid has no view at pitch " + FormatNumber(e.pitch, 3));
  }
}

}  // namespace

void RunOptions::Check() const {
  input.Check();
  lines.Check();
  ParseLifter(lifter);  // throws on a bad spec
  import.Check();
  lift.Check();
  render.Check();
  segment.Check();
  vectorize.Check();
  refine.Check();
  CheckOption(max_views >= 1 && max_views <= 100000, "--max-views", "must be 1 to 100000");
  const auto views = ParseGrid(grid, max_views);  // throws on a bad spec
  CheckOption(max_memory >= (size_t{64} << 20), "--max-memory", "must be at least 64 MiB");
  CheckMemory(static_cast<int>(views.size()), input.size);
  CheckRingExport({output.export_sprites, ".png", "--export-sprites", output.sprite_pitch, "--sprite-pitch"}, views, lifter);
  CheckRingExport({output.export_gif, ".gif", "--export-gif", output.animation_pitch, "--animation-pitch"}, views, lifter);
  CheckRingExport({output.export_webp, ".webp", "--export-webp", output.animation_pitch, "--animation-pitch"}, views, lifter);
  CheckRingExport({output.export_lottie, ".json", "--export-lottie", output.lottie_pitch, "--lottie-pitch"}, views, lifter);
  if (!output.export_gif.empty() || !output.export_webp.empty()) output.animation.Check();
  if (!output.export_lottie.empty()) output.lottie.Check();
  CheckOption(output.export_gaussians_count >= 1 && output.export_gaussians_count <= (size_t{50} << 20),
              "--export-gaussians-count", "must be 1 to 52428800");
  CheckOption(threads >= 0 && threads <= 1024, "--threads", "must be between 0 (all cores) and 1024");
}

nlohmann::json RunOptions::ToJson() const {
  return {{"input",
           {{"size", input.size},
            {"parts", ToString(input.parts)},
            {"max_file_bytes", input.load.max_file_bytes},
            {"max_elements", input.load.max_elements},
            {"max_depth", input.load.max_depth},
            {"max_expanded_elements", input.load.max_expanded_elements}}},
          {"grid", grid},
          {"flags", flags},
          {"lifter", lifter},
          {"import", {{"axes", ToString(import.axes)}, {"align", import.align}, {"align_size", import.align_size},
                      {"warn_iou", import.warn_iou}, {"trust_own_frame", import.trust_own_frame},
                      {"drawing_yaw", import.drawing_yaw}}},
          {"max_views", max_views},
          {"lines",
           {{"style", ToString(lines.style)},
            {"min_stroke_ink", lines.min_stroke_ink},
            {"min_body_area_widths", lines.min_body_area_widths},
            {"min_branch_widths", lines.min_branch_widths},
            {"crease_degrees", lines.crease_degrees},
            {"simplify_px", lines.simplify_px},
            {"smooth_widths", lines.smooth_widths}}},
          {"lift", lift.ToJson()},
          {"frame", ToString(frame)},
          {"render",
           {{"supersample", render.supersample},
            {"shading", ToString(render.shading)},
            {"splat_filter", ToString(render.splat_filter)}}},
          {"segment",
           {{"mode", ToString(segment.mode)},
            {"read", ToString(segment.read)},
            {"memory_views", segment.memory_views},
            {"memory_radius_deg", segment.memory_radius_deg},
            {"angle_falloff_deg", segment.angle_falloff_deg},
            {"depth_tolerance_px", segment.depth_tolerance_px},
            {"depth_step_px", segment.depth_step_px},
            {"color_tolerance", segment.color_tolerance},
            {"min_vote_share", segment.min_vote_share},
            {"superpixel_px", segment.superpixel_px},
            {"position_weight", segment.position_weight},
            {"appearance_top_k", segment.appearance_top_k},
            {"appearance_temperature", segment.appearance_temperature},
            {"small_region_share", segment.small_region_share},
            {"extend_delta_e", segment.extend_delta_e},
            {"merge_delta_e", segment.merge_delta_e},
            {"felzenszwalb_k", segment.felzenszwalb_k},
            {"auto_merge_delta_e", segment.auto_merge_delta_e}}},
          {"vectorize",
           {{"turdsize", vectorize.trace.turdsize},
            {"alphamax", vectorize.trace.alphamax},
            {"opttolerance", vectorize.trace.opttolerance},
            {"precision", vectorize.trace.precision},
            {"max_layers", vectorize.max_layers},
            {"gradient_max_layers", vectorize.gradient_max_layers},
            {"gradient_layer_delta_e", vectorize.gradient_layer_delta_e},
            {"svg_gradients", vectorize.svg_gradients},
            {"gradient_fit_delta_e", vectorize.gradient_fit_delta_e},
            {"image_fit_px", vectorize.image_fit_px},
            {"layer_delta_e", vectorize.layer_delta_e},
            {"overlap_px", vectorize.overlap_px}}},
          {"refine",
           {{"min_area", refine.min_area},
            {"min_area_resolved", refine.MinAreaFor(input.size)},
            {"palette_delta_e", refine.palette_delta_e},
            {"near_black_lightness", refine.near_black_lightness}}},
          {"output",
           {{"keep_rasters", output.keep_rasters},
            {"export_mesh", output.export_mesh.string()},
            {"export_gaussians", output.export_gaussians.string()},
            {"export_gaussians_count", output.export_gaussians_count},
            {"export_views", output.export_views.string()},
            {"export_sprites", output.export_sprites.string()},
            {"sprite_pitch", output.sprite_pitch},
            {"export_gif", output.export_gif.string()},
            {"export_webp", output.export_webp.string()},
            {"animation_pitch", output.animation_pitch},
            {"animation_fps", output.animation.fps},
            {"animation_background", output.animation.background ? ToHex(*output.animation.background) : "none"},
            {"export_lottie", output.export_lottie.string()},
            {"lottie_pitch", output.lottie_pitch},
            {"lottie_fps", output.lottie.fps}}},
          {"max_memory", max_memory},
          {"threads", threads}};
}

}  // namespace svg360
