#include "svg360/lift/inflate/inflate.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "svg360/util/error.h"
#include "svg360/util/progress.h"

#include "svg360/lift/inflate/lift_internal.h"

namespace svg360 {

using namespace lift_internal;

void InflateOptions::Check() const {
  CheckOption(depth > 0 && depth <= 10, "--depth", "must be in (0, 10]");
  CheckOption(max_half_thickness > 0 && max_half_thickness <= 1, "--max-thickness", "must be in (0, 1]");
  CheckOption(decal_inside > 0.5 && decal_inside <= 1, "--decal-inside", "must be in (0.5, 1]");
  CheckOption(grid_px >= 0 && grid_px <= 16, "--grid-px", "must be 0 (auto) to 16");
  CheckOption(merge_tolerance_px >= 0 && merge_tolerance_px <= 8, "--merge-tolerance", "must be in [0, 8] pixels");
  CheckOption(max_triangles > 0, "--max-triangles", "must be positive");
  CheckOption(thickness > 0 && thickness <= 1, "--thickness", "must be in (0, 1]");
  CheckOption(bevel >= 0 && bevel <= 1, "--bevel", "must be in [0, 1]");
  CheckOption(box_depth > 0 && box_depth <= 4, "--box-depth", "must be in (0, 4]");
  CheckOption(box_depth_height_weight >= 0 && box_depth_height_weight <= 1, "--box-depth-height-weight",
              "must be in [0, 1]");
  CheckOption(box_bevel >= 0 && box_bevel <= 1, "--box-bevel", "must be in [0, 1]");
  CheckOption(max_side_area >= 0 && max_side_area <= 4, "--max-side-area", "must be in [0, 4] (0 = no cap)");
  CheckOption(profile_box_depth > 0 && profile_box_depth <= 4, "--profile-box-depth", "must be in (0, 4]");
  CheckOption(profile_box_bevel >= 0 && profile_box_bevel <= 1, "--profile-box-bevel", "must be in [0, 1]");
  for (const auto& [id, shape] : part_shapes)
    CheckOption(shape != ShapePrior::kAuto, "--part-shape", "a part takes inflate, revolve or extrude, not auto (" + id + ")");
  for (const auto& [id, scale] : part_depths)
    CheckOption(scale > 0 && scale <= 8, "--part-depth", "a part's depth scale must be in (0, 8] (" + id + ")");
  CheckOption(depth_scale > 0 && depth_scale <= 8, "--depth-scale", "must be in (0, 8]");
  CheckOption(drawing_yaw >= -180 && drawing_yaw <= 180, "--drawing-yaw", "must be -180 to 180 degrees");
  CheckOption(seal_cracks_px >= 0 && seal_cracks_px <= 16, "--seal-cracks", "must be 0 (off) to 16 pixels");
}

nlohmann::json InflateOptions::ToJson() const {
  return {{"depth", depth},
          {"max_half_thickness", max_half_thickness},
          {"decal_inside", decal_inside},
          {"grid_px", grid_px},
          {"merge_tolerance_px", merge_tolerance_px},
          {"back", ToString(back)},
          {"depth_model", ToString(depth_model)},
          {"box_depth", box_depth},
          {"box_depth_height_weight", box_depth_height_weight},
          {"box_bevel", box_bevel},
          {"max_side_area", max_side_area},
          {"profile_box_depth", profile_box_depth},
          {"profile_box_bevel", profile_box_bevel},
          {"far_side_twins", far_side_twins},
          {"shape", ToString(shape)},
          {"part_shapes", [&] {
             nlohmann::json j = nlohmann::json::object();
             for (const auto& [id, s] : part_shapes) j[id] = ToString(s);
             return j;
           }()},
          {"part_depths", [&] {
             nlohmann::json j = nlohmann::json::object();
             for (const auto& [id, d] : part_depths) j[id] = d;
             return j;
           }()},
          {"flat_parts", flat_parts},
          {"depth_scale", depth_scale},
          {"depth_prior", depth_prior},
          {"drawing_yaw", drawing_yaw},
          {"seal_cracks_px", seal_cracks_px},
          {"thickness", thickness},
          {"bevel", bevel}};
}

nlohmann::json DepthPriorJson(const DepthPrior& prior) {
  return {{"name", prior.name}, {"words", prior.words}, {"factor", prior.factor}};
}

nlohmann::json LiftReport::ToJson() const {
  nlohmann::json parts_json = nlohmann::json::array();
  for (const Entry& e : parts) {
    nlohmann::json j = {{"label", e.label}, {"role", e.role}};
    if (e.role == "decal") j["on"] = e.parent;
    if (e.role == "body") {
      j["shape"] = ToString(e.shape);
      j["triangles"] = e.triangles;
      j["max_half_thickness"] = e.max_half_thickness;
      if (e.depth_scale != 1) j["depth"] = e.depth_scale;
    }
    if (e.flat) j["flat"] = true;
    parts_json.push_back(j);
  }
  return {{"depth_model", ToString(depth_model)},
          {"far_side_twins", far_side_twins},
          {"shape", ToString(shape)},
          {"shape_reason", shape_reason},
          {"cues", cues.ToJson()},
          {"side_over_front_area", side_over_front_area},
          {"side_area_scale", side_area_scale},
          {"depth_prior", DepthPriorJson(depth_prior)},
          {"sealed_crack_pixels", sealed_crack_pixels},
          {"parts", parts_json},
          {"seconds", {{"layers", seconds_layers}, {"solve", seconds_solve}, {"mesh", seconds_mesh}}}};
}

namespace {

// The part index of every id in `ids`; an id the drawing lacks is an InputError naming `flag`.
std::vector<int> PartIndices(const Drawing& drawing, const std::vector<std::string>& ids, const std::string& flag) {
  std::vector<int> indices;
  for (const std::string& id : ids) {
    const auto it = std::find_if(drawing.parts.begin(), drawing.parts.end(), [&](const Part& p) { return p.id == id; });
    if (it == drawing.parts.end()) throw InputError(flag + ": " + drawing.doc.source + " has no part with id '" + id + "'");
    indices.push_back(int(it - drawing.parts.begin()));
  }
  return indices;
}

// Each part's depth scale (--part-depth); a part that is a decal takes none.
std::vector<float> PartDepthScales(const Drawing& drawing, const BodyPlan& plan, const InflateOptions& options) {
  std::vector<float> scale(drawing.parts.size(), 1.f);
  for (const auto& [id, s] : options.part_depths) {
    const int i = PartIndices(drawing, {id}, "--part-depth").front();
    if (plan.root[i] != 0)
      throw InputError("--part-depth: part '" + id + "' of " + drawing.doc.source + " is painted on part '" +
                       drawing.parts[plan.root[i] - 1].id + "' (a sticker): change that part's depth");
    scale[i] = float(s);
  }
  return scale;
}

// Whether two layers both paint (alpha > 0) on 4 pixels or more.
bool LayersOverlap(const Layer& a, const Layer& b) {
  const cv::Rect both = a.roi & b.roi;
  int shared = 0;
  for (int y = both.y; y < both.y + both.height && shared < 4; ++y)
    for (int x = both.x; x < both.x + both.width; ++x) shared += a.AlphaAt(x, y) > 0 && b.AlphaAt(x, y) > 0;
  return shared >= 4;
}

// The bodies that fade (issue 40 §4). Those with nothing painted over them are glows on top,
// lifted on their own (BodyPlan::glow_on_top). In the object model the others are part of the
// one surface: seen through, they are textured with what they are painted over, so every
// earlier part their layer overlaps is one of their members too (traced whole beneath them).
void PlanFadingBodies(const Drawing& drawing, const InflateOptions& options, BodyPlan& plan) {
  const size_t n = drawing.parts.size();
  plan.glow_on_top.assign(n, 0);
  for (size_t b = 0; b < n; ++b) {
    if (plan.root[b] != 0 || !drawing.parts[b].fades) continue;
    const Layer& glow = drawing.layers[b];
    plan.glow_on_top[b] = std::none_of(drawing.layers.begin() + long(b) + 1, drawing.layers.end(),
                                       [&](const Layer& over) { return LayersOverlap(glow, over); });
    if (plan.glow_on_top[b] || options.depth_model != DepthModel::kObject) continue;
    for (size_t p = 0; p < b; ++p)
      if (LayersOverlap(glow, drawing.layers[p])) plan.members[b + 1].push_back(int(p) + 1);
  }
}

BodyPlan PlanBodies(const Drawing& drawing, const InflateOptions& options, LiftReport& rep) {
  BodyPlan plan;
  const std::vector<int> flat = PartIndices(drawing, options.flat_parts, "--part-flat");
  plan.root = ClassifyDecals(drawing, options.decal_inside, flat);
  const std::vector<int>& root = plan.root;
  const int n = static_cast<int>(drawing.parts.size());
  plan.members.assign(n + 1, {});
  plan.hidden_on.assign(n + 1, {});
  for (int i = 0; i < n; ++i) {
    const int label = i + 1;
    plan.members[root[i] == 0 ? label : root[i]].push_back(label);
    LiftReport::Entry e;
    e.label = label;
    e.role = root[i] == 0 ? "body" : "decal";
    e.parent = root[i];
    e.flat = std::find(flat.begin(), flat.end(), i) != flat.end();
    rep.parts.push_back(e);
  }
  plan.depth_scale = PartDepthScales(drawing, plan, options);
  for (int i = 0; i < n; ++i) rep.parts[i].depth_scale = plan.depth_scale[i];
  // A decal painted over a body that lies between it and its root in paint order (a mouth line
  // on the muzzle in front of the head it is painted on) is painted on that body too, or the
  // body would hide it in the front view. On its root it is left out where such a body covers
  // it (turning would show it twice).
  for (int d = 0; d < n; ++d) {
    if (root[d] == 0) continue;
    const Layer& decal = drawing.layers[d];
    const double drawn = DrawnAlpha(drawing.parts[d]);  // half its peak (a see-through decal's is its opacity)
    cv::Mat covered(decal.roi.size(), CV_8U, cv::Scalar(0));
    for (int b = root[d]; b < d; ++b) {  // 0-based b: the bodies painted after the root
      if (root[b] != 0) continue;
      const Layer& body = drawing.layers[b];
      const cv::Rect both = decal.roi & body.roi;
      int shared = 0;
      cv::Mat here(decal.roi.size(), CV_8U, cv::Scalar(0));
      for (int y = both.y; y < both.y + both.height; ++y)
        for (int x = both.x; x < both.x + both.width; ++x)
          if (body.rgba.at<cv::Vec4b>(y - body.roi.y, x - body.roi.x)[3] >= 128) {
            here.at<uint8_t>(y - decal.roi.y, x - decal.roi.x) = 255;
            shared += decal.rgba.at<cv::Vec4b>(y - decal.roi.y, x - decal.roi.x)[3] >= drawn;
          }
      if (shared >= 4) {
        plan.members[b + 1].push_back(d + 1);
        covered |= here;
      }
    }
    if (cv::countNonZero(covered) > 0) plan.hidden_on[root[d]][d + 1] = covered;
  }
  PlanFadingBodies(drawing, options, plan);
  for (std::vector<int>& m : plan.members) std::sort(m.begin(), m.end());  // paint order
  return plan;
}

// The drawing's prior (auto: from its cues) and each body's.
std::function<ShapePrior(int)> ResolveShapes(const Drawing& drawing, const BodyPlan& plan, const InflateOptions& options,
                                             const cv::Rect& bbox, LiftReport& rep) {
  rep.cues = MeasureShapeCues(drawing, plan.root);
  if (options.shape == ShapePrior::kAuto) {
    rep.shape = options.depth_model == DepthModel::kObject ? ChooseObjectShape(rep.cues, &rep.shape_reason)
                                                           : ChooseShape(rep.cues, &rep.shape_reason);
  } else {
    rep.shape = options.shape;
    rep.shape_reason = "--shape " + ToString(options.shape);
  }
  for (const auto& part_shape : options.part_shapes) {
    const std::string& id = part_shape.first;
    if (std::none_of(drawing.parts.begin(), drawing.parts.end(), [&](const Part& p) { return p.id == id; }))
      throw InputError("--part-shape: " + drawing.doc.source + " has no part with id '" + id + "'");
  }
  spdlog::info("lift: {} depth, shape {} ({}); cues {}", ToString(options.depth_model), ToString(rep.shape),
               rep.shape_reason, rep.cues.ToJson().dump());
  const double axis_px = bbox.x + bbox.width / 2.0;
  const bool per_part_auto = options.depth_model == DepthModel::kParts;
  return [&drawing, &options, &rep, axis_px, per_part_auto](int i) {
    for (const auto& [id, shape] : options.part_shapes)
      if (id == drawing.parts[i].id) return shape;
    if (drawing.parts[i].fades) return ShapePrior::kRound;  // a glow: a volume of light, as deep as it is wide
    // A revolved drawing revolves the bodies symmetric about its axis; the others (a teapot's
    // spout and handle) keep inflation.
    if (per_part_auto && rep.shape == ShapePrior::kRevolve && options.shape == ShapePrior::kAuto &&
        MirrorIou(LayerMaskOnRaster(drawing.layers[i], drawing.raster.size()), axis_px) < 0.8)
      return ShapePrior::kInflate;
    return rep.shape;
  };
}

// InflateOptions::drawing_yaw: the lifted side unfolded in width and turned by -D about the up
// axis (seen from yaw D is seen from yaw 0 after the object turns by -D, as the import's
// --drawing-yaw does). The unfolding is the factor in [1, 2] that makes the turned object as
// wide at yaw 0 as the drawing: 1 / cos D for a flat one, less for a deep one, whose depth shows.
// Texture coordinates stay with their vertices.
void TurnToDrawingYaw(Asset3D& asset, double drawing_yaw_degrees) {
  const double yaw = drawing_yaw_degrees * M_PI / 180, c = std::cos(yaw), s = std::sin(yaw);
  std::vector<Eigen::Vector3f>& positions = asset.mesh.positions;
  if (positions.empty()) return;
  const auto width_at_yaw0 = [&](double unfold) {
    double lo = 1e30, hi = -1e30;
    for (const Eigen::Vector3f& p : positions) {
      const double x = unfold * p.x() * c - p.z() * s;  // x of AngleAxis(-yaw, up) * (unfold x, y, z)
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    return hi - lo;
  };
  double lo_x = 1e30, hi_x = -1e30;
  for (const Eigen::Vector3f& p : positions) lo_x = std::min(lo_x, double(p.x())), hi_x = std::max(hi_x, double(p.x()));
  const double drawn = hi_x - lo_x;
  double low = 1, high = 2;
  if (width_at_yaw0(low) >= drawn) high = low;
  for (int i = 0; i < 30 && high - low > 1e-4; ++i) (width_at_yaw0(0.5 * (low + high)) > drawn ? high : low) = 0.5 * (low + high);
  const float unfold = float(low);
  const Eigen::Matrix3f turn = Eigen::AngleAxisf(float(-yaw), Eigen::Vector3f::UnitY()).toRotationMatrix();
  for (Eigen::Vector3f& p : positions) {
    p.x() *= unfold;
    p = turn * p;
  }
}

}  // namespace

Asset3D InflateDrawing(const Drawing& input, const InflateOptions& options, LiftReport* report) {
  options.Check();
  LiftFrame frame;
  frame.size = input.size();
  frame.g = options.grid_px > 0 ? options.grid_px : std::max(1, (int)std::lround(frame.size / 256.0));
  frame.n = (frame.size + frame.g - 1) / frame.g;
  frame.spacing = double(frame.g) / frame.size;

  Asset3D asset;
  asset.size = frame.size;
  asset.view_size = frame.size;
  asset.scale = frame.size;
  cv::Mat alpha;
  cv::extractChannel(input.raster, alpha, 3);
  const cv::Rect bbox = cv::boundingRect(alpha);
  asset.input_center = {bbox.x + bbox.width / 2.0, bbox.y + bbox.height / 2.0};
  asset.part_opacity.assign(input.parts.size() + 1, 1.f);
  for (size_t i = 0; i < input.parts.size(); ++i) asset.part_opacity[i + 1] = float(std::clamp(input.parts[i].opacity, 0.0, 1.0));
  asset.center = asset.input_center;
  frame.input_center = asset.input_center;
  const double longest = double(std::max(bbox.width, bbox.height)) / frame.size;
  const float cap = static_cast<float>(options.max_half_thickness * longest);

  LiftReport local_report;
  LiftReport& rep = report ? *report : local_report;
  rep = LiftReport{};
  rep.depth_model = options.depth_model;

  auto t0 = Clock::now();
  BodyPlan plan = PlanBodies(input, options, rep);  // step 2
  rep.seconds_layers = Since(t0);
  // The cues read the drawing as it is drawn; they were fitted on traced drawings, cracks and all.
  const std::function<ShapePrior(int)> body_shape = ResolveShapes(input, plan, options, bbox, rep);
  // Step 0 for a box: its cracks sealed, so that it is one solid (a round or inflated lift is not
  // sealed: its depth follows the outline, and the cracks' dips kept the flat ones flat).
  std::optional<Drawing> sealed;
  if (rep.shape == ShapePrior::kExtrude)
    sealed = SealHairlineCracks(input, int(std::lround(options.seal_cracks_px * input.size() / 512.0)),
                                &rep.sealed_crack_pixels);
  if (sealed) {  // the bodies planned again on the sealed drawing, their time counted with the first plan's
    const auto t_replan = Clock::now();
    rep.parts.clear();
    plan = PlanBodies(*sealed, options, rep);
    rep.seconds_layers += Since(t_replan);
  }
  const Drawing& drawing = sealed ? *sealed : input;
  if (options.depth_model == DepthModel::kObject) {
    // A box seen from the front is as deep as a fraction of a weighted mean of its width and
    // height (box_depth_height_weight), one seen side-on (a vehicle) as a multiple of its height.
    InflateOptions object_options = options;
    const double e = options.box_depth_height_weight;
    double box_depth = options.box_depth * std::pow(double(bbox.width), 1 - e) * std::pow(double(bbox.height), e);
    if (IsProfile(rep.cues)) {
      box_depth = options.profile_box_depth * bbox.height;
      // A short box on wheels (a line icon's truck) 1.5 times its height deep would be deeper than long.
      if (IsShortBoxyLineProfile(rep.cues)) box_depth = kShortProfileBoxDepth * bbox.width;
      object_options.box_bevel = options.profile_box_bevel;
    }
    const float box_half = static_cast<float>(0.5 * box_depth / frame.size);
    LiftObjectSurface(drawing, plan, frame, object_options, body_shape, cap, box_half, rep, asset);
  } else {
    const float slab_half = static_cast<float>(0.5 * options.thickness * longest);
    LiftBodiesOnTheirOwn(drawing, plan, frame, options, body_shape, cap, slab_half, rep, asset);
  }
  rep.depth_prior = DepthPrior{};
  rep.depth_prior.name = DrawingName(drawing.doc);
  if (options.depth_prior && options.shape == ShapePrior::kAuto && options.depth_model == DepthModel::kObject)
    rep.depth_prior = LookUpDepthPrior(rep.depth_prior.name);
  if (const double z_scale = options.depth_scale * rep.depth_prior.factor; z_scale != 1) {
    for (Eigen::Vector3f& p : asset.mesh.positions) p.z() *= float(z_scale);
    for (LiftReport::Entry& e : rep.parts) e.max_half_thickness *= float(z_scale);
  }
  // A body of revolution looks the same from every yaw: nothing to unfold or turn.
  if (options.drawing_yaw != 0 && rep.shape != ShapePrior::kRevolve) TurnToDrawingYaw(asset, options.drawing_yaw);
  for (const Eigen::Vector3f& p : asset.mesh.positions) asset.bounding_radius = std::max<double>(asset.bounding_radius, p.norm());
  spdlog::info("lift: {} bodies, {} triangles, bounding radius {:.3f}", asset.bodies.size(), asset.mesh.faces.size(),
               asset.bounding_radius);
  return asset;
}

}  // namespace svg360
