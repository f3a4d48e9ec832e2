// --depth-model object: one closed surface over the drawing's whole silhouette.
#include "svg360/lift/inflate/lift_internal.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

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

namespace svg360::lift_internal {

namespace {

// The body (label, 0 = none) on top at every lift grid point (`top`), or the one painted first.
std::vector<int> BodyPerPoint(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame, bool top) {
  std::vector<int> owner(size_t(frame.n) * frame.n, 0);
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (plan.root[i] != 0 || plan.glow_on_top[i]) continue;  // lifted on its own, in front
    const Layer& layer = drawing.layers[i];
    if (layer.roi.area() == 0) continue;
    const LayerSampler sample(layer, drawing.parts[i].fades);
    for (int j = std::max(0, layer.roi.y / frame.g); j <= std::min(frame.n - 1, (layer.roi.y + layer.roi.height) / frame.g); ++j)
      for (int k = std::max(0, layer.roi.x / frame.g); k <= std::min(frame.n - 1, (layer.roi.x + layer.roi.width) / frame.g); ++k) {
        int& o = owner[size_t(j) * frame.n + k];
        if ((top || o == 0) && sample(k * frame.g, j * frame.g) >= 0.5f) o = int(i) + 1;
      }
  }
  return owner;
}

// A part given its own shape (--part-shape) follows that shape over its own mask where it is the
// top layer; the surface stays continuous (edges interpolate between the two sides).
void ApplyPartShapes(const Drawing& drawing, const BodyPlan& plan, const std::vector<int>& owner, const BodyGrid& grid,
                     const LiftFrame& frame, const InflateOptions& options,
                     const std::function<ShapePrior(int)>& body_shape, float cap, float slab_half, LiftReport& rep,
                     std::vector<float>& half) {
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (plan.root[i] != 0 || plan.glow_on_top[i]) continue;  // lifted on its own
    rep.parts[i].shape = body_shape(int(i));
    if (rep.parts[i].shape == rep.shape) continue;
    const LayerSampler sample(drawing.layers[i], drawing.parts[i].fades);
    const BodyGrid own = GridOver(drawing.layers[i].roi, sample, frame.g);
    if (own.inside_points.empty()) continue;
    const std::vector<float> own_half =
        HalfThickness(rep.parts[i].shape, own, ContourCrossings(own, sample, frame.g), frame, options, cap, slab_half, false);
    for (size_t u = 0; u < own.inside_points.size(); ++u) {
      const int idx = own.inside_points[u];
      const int gi = own.i0 + idx % own.w, gj = own.j0 + idx / own.w;
      if (gi >= 0 && gj >= 0 && gi < frame.n && gj < frame.n && owner[size_t(gj) * frame.n + gi] == int(i) + 1)
        half[grid.unknown[grid.Index(gi, gj)]] = own_half[u];
    }
  }
}

// The side silhouette's area over the drawing's, of a surface symmetric about the mid-plane: each
// grid row is as wide, seen from the side, as twice its largest half thickness.
double SideOverFrontArea(const BodyGrid& grid, const LiftFrame& frame, const std::vector<float>& half) {
  std::vector<float> row_max(grid.h, 0.f);
  for (size_t u = 0; u < grid.inside_points.size(); ++u) {
    float& m = row_max[grid.inside_points[u] / grid.w];
    m = std::max(m, half[u]);
  }
  double side = 0;
  for (float m : row_max) side += 2 * m / frame.spacing;
  return grid.inside_points.empty() ? 0 : side / double(grid.inside_points.size());
}

// InflateOptions::max_side_area: the surface scaled in depth so that, turned a quarter, it
// covers at most that share of the drawing's area.
void CapSideArea(const BodyGrid& grid, const LiftFrame& frame, double max_side_area, LiftReport& rep,
                 std::vector<float>& half) {
  rep.side_over_front_area = SideOverFrontArea(grid, frame, half);
  rep.side_area_scale = 1;
  if (max_side_area <= 0 || rep.side_over_front_area <= max_side_area) return;
  rep.side_area_scale = max_side_area / rep.side_over_front_area;
  for (float& h : half) h *= float(rep.side_area_scale);
}

// --part-depth: the surface is that much thicker where the part is the top layer (the mesher
// joins the sides where the thickness steps, as for --part-shape).
void ScalePartDepths(const BodyPlan& plan, const LiftFrame& frame, ObjectField& field) {
  if (std::all_of(plan.depth_scale.begin(), plan.depth_scale.end(), [](float s) { return s == 1.f; })) return;
  for (size_t u = 0; u < field.grid.inside_points.size(); ++u) {
    const int idx = field.grid.inside_points[u];
    const int label = field.owner[size_t(idx / field.grid.w - 1) * frame.n + (idx % field.grid.w - 1)];
    if (label > 0) field.half[u] *= plan.depth_scale[label - 1];
  }
}

// Step 3 of the object model: the half thickness under the drawing's prior, parts given their
// own shape (--part-shape) following theirs.
void SolveObjectHalfThickness(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                              const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                              float slab_half, LiftReport& rep, ObjectField& field) {
  field.half = HalfThickness(rep.shape, field.grid, field.crossing, frame, options, cap, slab_half, true,
                             IsProfile(rep.cues) ? kThinPartRadius : kFrontThinPartRadius);
  ApplyPartShapes(drawing, plan, field.owner, field.grid, frame, options, body_shape, cap, slab_half, rep, field.half);
  if (rep.shape != ShapePrior::kRevolve) CapSideArea(field.grid, frame, options.max_side_area, rep, field.half);
  ScalePartDepths(plan, frame, field);
}

// Step 4 (profiles): the limbs to twin on the far side. A profile standing on one stalk under
// the whole rest (FindStalk) is re-solved as revolved first when the prior was chosen
// automatically: a tree's crown, a lampshade or a mushroom's cap is round about its stalk, so
// seen from the side it is about as wide as from the front, which inflation of the profile
// (a thin crown) is not (docs/lift.md). Only a profile at most kMaxStalkAspect times as wide as
// tall: a long one on a fin or a leg reaching the bottom (a whale, a rat, a swordfish) is an
// animal, and revolving its length about the stalk makes a disc as deep as it is long.
std::vector<Limb> PlanFarSide(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                              const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                              float slab_half, LiftReport& rep, ObjectField& field) {
  if (!options.far_side_twins || !IsProfile(rep.cues)) return {};
  std::vector<Limb> limbs = FindLimbs(field.owner, field.grid, field.half, frame);
  if (options.shape == ShapePrior::kAuto && FindStalk(limbs) && rep.shape != ShapePrior::kRevolve &&
      rep.cues.aspect <= kMaxStalkAspect) {
    rep.shape = ShapePrior::kRevolve;
    rep.shape_reason = "a profile standing on one stalk under the whole rest (a tree, a lamp, a mushroom): revolved";
    SolveObjectHalfThickness(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
    limbs = FindLimbs(field.owner, field.grid, field.half, frame);
  }
  return TwinnedLimbs(std::move(limbs));
}

// The glows on top (BodyPlan::glow_on_top) are not part of the object's surface: each is a
// see-through body of its own over the object's front (where it lies over the object; continued
// smoothly where it reaches past it), so the object stays whole under it, seen from the side or above.
void LiftFadingBodies(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame, const InflateOptions& options,
                      const std::function<ShapePrior(int)>& body_shape, float cap, float slab_half,
                      const ObjectField& field, LiftReport& rep, Asset3D& asset) {
  if (std::none_of(plan.glow_on_top.begin(), plan.glow_on_top.end(), [](uint8_t g) { return g != 0; })) return;
  // On a grid kGlowGridFactor times coarser: a soft volume needs no fine facets (its outline
  // still crosses cells where its alpha does); at the object's spacing a wide glow was 100,000
  // triangles, most of a run.
  LiftFrame coarse = frame;
  coarse.g = frame.g * kGlowGridFactor;
  coarse.n = (frame.size + coarse.g - 1) / coarse.g;
  coarse.spacing = double(coarse.g) / frame.size;
  std::vector<float> front(size_t(coarse.n) * coarse.n, kNoSurface);  // the object's front, sampled
  for (size_t u = 0; u < field.grid.inside_points.size(); ++u) {
    const int idx = field.grid.inside_points[u];
    const int gi = field.grid.i0 + idx % field.grid.w, gj = field.grid.j0 + idx / field.grid.w;
    if (gi % kGlowGridFactor == 0 && gj % kGlowGridFactor == 0)
      front[size_t(gj / kGlowGridFactor) * coarse.n + gi / kGlowGridFactor] = field.half[u];
  }
  for (size_t i = 0; i < drawing.parts.size(); ++i)
    if (plan.glow_on_top[i] && drawing.layers[i].roi.area() > 0)
      LiftBodyOnItsOwn(drawing, plan, coarse, options, body_shape(int(i)), cap, slab_half, int(i), front, rep, asset);
}

}  // namespace

void LiftObjectSurface(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                       const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                       float slab_half, LiftReport& rep, Asset3D& asset) {
  auto tsolve = Clock::now();
  ObjectField field;
  field.owner = BodyPerPoint(drawing, plan, frame, true);
  field.back_owner = BodyPerPoint(drawing, plan, frame, false);
  field.grid = ObjectGrid(field.owner, frame);
  if (field.grid.inside_points.empty()) {
    LiftFadingBodies(drawing, plan, frame, options, body_shape, cap, slab_half, field, rep, asset);
    return;
  }
  field.crossing = ContourCrossings(field.grid, LayerSampler(WholeDrawing(drawing, plan.glow_on_top)), frame.g);
  SolveObjectHalfThickness(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
  const std::vector<Limb> limbs = PlanFarSide(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
  for (int u = 0; u < int(field.grid.inside_points.size()); ++u) {
    const int idx = field.grid.inside_points[u];
    const int label = field.owner[size_t(idx / field.grid.w - 1) * frame.n + (idx % field.grid.w - 1)];
    rep.parts[label - 1].max_half_thickness = std::max(rep.parts[label - 1].max_half_thickness, field.half[u]);
  }
  rep.seconds_solve += Since(tsolve);

  auto tmesh = Clock::now();
  // The bodies' textures depend on neither the mesh nor one another: every planned body's is
  // composed in parallel while the surface is meshed (which runs on one thread); the mesh then
  // says which bodies it has and in what order.
  const auto compose = [&](int label) {
    return ComposeBodyTexture(drawing, label, plan.members.at(label), options.back, plan.hidden_on.at(label));
  };
  std::vector<std::optional<BodyTexture>> textures(drawing.parts.size() + 1);  // by label
  tbb::task_group composing;
  composing.run([&] {
    tbb::parallel_for(size_t(1), textures.size(), [&](size_t label) {
      if (plan.root[label - 1] == 0) textures[label] = compose(int(label));
    });
  });
  std::map<int, int> body_of_label;
  auto body_index = [&](int label) { return body_of_label.emplace(label, int(body_of_label.size())).first->second; };
  MeshObject(drawing, frame, field, limbs, plan.glow_on_top, float(options.merge_tolerance_px / frame.size), body_index,
             asset.mesh);
  rep.far_side_twins = static_cast<int>(limbs.size());
  CheckTriangleLimit(drawing, asset.mesh, options);  // throws after cancelling and waiting for the textures
  composing.wait();
  std::vector<int> label_of_body(body_of_label.size());
  for (const auto& [label, index] : body_of_label) label_of_body[index] = label;
  asset.bodies.resize(label_of_body.size());
  for (size_t b = 0; b < label_of_body.size(); ++b) {
    std::optional<BodyTexture>& texture = textures.at(size_t(label_of_body[b]));
    asset.bodies[b] = texture ? std::move(*texture) : compose(label_of_body[b]);
  }
  for (size_t f = 0; f < asset.mesh.faces.size(); ++f) rep.parts[label_of_body[asset.mesh.face_body[f]] - 1].triangles++;
  rep.seconds_mesh += Since(tmesh);
  LiftFadingBodies(drawing, plan, frame, options, body_shape, cap, slab_half, field, rep, asset);
}

}  // namespace svg360::lift_internal
