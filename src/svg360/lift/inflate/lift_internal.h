// The lift's internals (lift/inflate/, not part of the stage's interface): the grid every body is
// lifted on, what the lift plans, and the steps the two depth models share. inflate.cc runs them:
//   thickness.cc      half-thickness fields of a body over its grid (inflate, revolve, extrude,
//                     round) and the outline's crossings;
//   parts_model.cc    --depth-model parts: each body on its own, attached to those under it;
//   object_model.cc   --depth-model object: one closed surface over the whole silhouette;
//   object_mesher.cc  that surface's mesh (front and back sheets, sealed at the outline);
//   limbs.cc          thin limbs of a profile and their far-side twins;
//   seal.cc           hairline cracks between the drawing's regions sealed first.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <chrono>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "svg360/lift/inflate/inflate.h"

namespace svg360::lift_internal {


using Clock = std::chrono::steady_clock;

inline double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

inline constexpr float kNoSurface = -std::numeric_limits<float>::infinity();

// Grid neighbour directions in the order right, down, left, up (image coordinates).
inline constexpr int kDx[4] = {1, 0, -1, 0};

inline constexpr int kDy[4] = {0, 1, 0, -1};

// Corners of a grid cell in walking order (right, down, left, up between them): walking from
// corner k to corner k + 1 goes in direction k.
inline constexpr int kCornerDx[4] = {0, 1, 1, 0}, kCornerDy[4] = {0, 0, 1, 1};

// One body's grid: points (i, j) of the global grid (pixel (g*i, g*j), continuous position
// (g*i + 0.5, g*j + 0.5)) over the body's bounding box plus a margin of one outside point.
struct BodyGrid {
  int i0 = 0, j0 = 0, w = 0, h = 0;  // region in global grid indices
  std::vector<float> alpha;          // normalised alpha (layer alpha / its peak) at each point
  std::vector<int> unknown;          // index of the point among inside points, -1 outside
  std::vector<int> inside_points;    // region index of every inside point
  int Index(int i, int j) const { return (j - j0) * w + (i - i0); }
  bool Contains(int i, int j) const { return i >= i0 && j >= j0 && i < i0 + w && j < j0 + h; }
  bool Inside(int i, int j) const { return Contains(i, j) && unknown[Index(i, j)] >= 0; }
};

class LayerSampler {
 public:
  // `fades`: the layer is a part that fades (Part::fades), drawn wherever it paints: any alpha
  // samples as at least 0.5.
  explicit LayerSampler(const Layer& layer, bool fades = false) : layer_(layer) {
    cv::Mat alpha;
    cv::extractChannel(layer.rgba, alpha, 3);
    double peak = 0;
    cv::minMaxLoc(alpha, nullptr, &peak);
    inv_peak_ = fades ? 0.5f : peak > 0 ? 1.f / float(peak) : 0.f;
  }
  // Normalised alpha of pixel (x, y) (its layer's alpha over its peak, at most 1; the outline
  // lies at 0.5); 0 outside the layer.
  float operator()(int x, int y) const {
    if (!layer_.roi.contains({x, y})) return 0.f;
    return std::min(1.f, layer_.rgba.at<cv::Vec4b>(y - layer_.roi.y, x - layer_.roi.x)[3] * inv_peak_);
  }

 private:
  const Layer& layer_;
  float inv_peak_ = 0;
};

// The lift grid shared by every body: points (i, j) at pixel (g i, g j), continuous position
// (g i + 0.5, g j + 0.5); object coordinates centred on the drawing's bounding box.
struct LiftFrame {
  int size = 0, g = 1, n = 0;  // raster side, grid spacing in pixels, grid points per side
  double spacing = 0;          // grid spacing in object units
  Eigen::Vector2d input_center{0, 0};
  Eigen::Vector2f ToObject(double u, double v) const {
    return Eigen::Vector2f(float((u - input_center.x()) / size), float((input_center.y() - v) / size));
  }
};

// Step 2: which parts are bodies, and what each body's texture carries.
struct BodyPlan {
  std::vector<int> root;                          // per part (0-based): its root body's label, 0 = a body
  std::vector<std::vector<int>> members;          // per label: the labels painted on its texture, paint order
  std::vector<std::map<int, cv::Mat>> hidden_on;  // per root: decal label -> mask (decal roi) left out there
  std::vector<float> depth_scale;                 // per part (0-based): --part-depth, 1 = none
  // Per part (0-based): a body that fades (a glow) with nothing painted over it. The object
  // model lifts it on its own in front of the object surface, which stays whole under it; a
  // glow that later parts cover is part of the surface, textured with what it is painted over.
  std::vector<uint8_t> glow_on_top;
};

// Far-side completion (issue 16; Monster Mash duplicates the parts a profile draws once): in a
// profile, thin limbs that hang below the body (legs) exist on both sides of the body's
// mid-plane; those standing on it (ears, antlers) are found too, and stay on it. Limbs are what an opening of the silhouette by a disk of
// 0.3 x the body's largest inscribed radius takes away, when longer (vertically) than twice
// their mean width and touching the rest at their top or bottom end; each is twinned at
// +-0.6 x the body's half thickness where it attaches (TwinnedLimbs).
struct Limb {
  std::vector<int> owner;  // the limb's points with their owners, 0 elsewhere (lift grid)
  float offset = 0;        // object units from the mid-plane
  bool stands = false;     // attached at its top and reaching the silhouette's bottom (a leg)
  bool carries = false;    // stands, and the rest of the silhouette ends above its middle (a trunk)
};

// The object's surface before meshing: who owns each grid point (front and back sheet), the
// grid, the outline's crossings (from the drawing's own alpha, the union of the layers) and the
// half thickness of every inside point.
struct ObjectField {
  std::vector<int> owner, back_owner;
  BodyGrid grid;
  std::vector<std::array<float, 4>> crossing;
  std::vector<float> half;
};

// The object model meshes a glow on top (BodyPlan::glow_on_top) on a grid this many times
// coarser than the object's.
inline constexpr int kGlowGridFactor = 4;

// Object-model boxes: a part of the outline narrower than a disc of this fraction of the box's
// half depth is a thin part (see ExtrudedHalfThickness): a tank's gun stays a rod. 0.2; more cuts
// into a turret (docs/lift.md).
inline constexpr double kThinPartRadius = 0.2;

// The same for a box seen from the front. 0.35: a gate's posts and tie beam (a tenth of its width)
// stay rods instead of slabs across the whole box (docs/lift.md).
inline constexpr double kFrontThinPartRadius = 0.35;

// ---- thickness.cc

// Fraction t in (0, 1] of the way from inside point p to its outside neighbour in direction d
// where the alpha crosses 0.5, interpolated linearly between the pixels along the grid edge.
float EdgeCrossing(const LayerSampler& alpha, int px, int py, int d, int g);

// Step 1 on the lift grid: the points of `sample`'s layer (alpha >= 0.5) over `roi` plus a
// margin of one outside point, and the sub-pixel contour crossing of each inside point.
BodyGrid GridOver(const cv::Rect& roi, const LayerSampler& sample, int g);

// Crossing fraction per inside point and direction (1 where the neighbour is inside).
std::vector<std::array<float, 4>> ContourCrossings(const BodyGrid& grid, const LayerSampler& sample, int g);

// Step 3, round (issue 16): the union of the outline's inscribed balls, so every cross-section
// is a circle: a tube (leg, neck, torso seen in profile) is as deep as it is wide and a disk
// becomes a sphere. Poisson inflation makes a strip sqrt(2) times deeper than wide, which is
// what made profiles 1.1-1.4x too fat. With D the distance to the outline,
// z(p)^2 = max_q D(q)^2 - |p - q|^2 = -min_q (|p - q|^2 - D(q)^2), a separable lower envelope.
std::vector<float> RoundHalfThickness(const BodyGrid& grid, double spacing);

// Step 3 dispatch: the half thickness of every inside point of `grid` under `shape`.
// `slab_half`: extrude's half thickness (object units). `object`: the whole object's surface
// (revolve per row run, the box's own bevel) rather than one body's.
std::vector<float> HalfThickness(ShapePrior shape, const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing,
                                 const LiftFrame& frame, const InflateOptions& options, float cap, float slab_half,
                                 bool object, double thin_radius = kThinPartRadius);

float MaxOf(const std::vector<float>& v);

// ---- object_mesher.cc

// A convex polygon (walk order) on one sheet, fan-triangulated: the front sheet (0) counter-
// clockwise seen from the front, the back sheet (1) reversed.
void AppendSheet(Mesh& mesh, const std::vector<int>& polygon, int sheet, int body_index);

void CheckTriangleLimit(const Drawing& drawing, const Mesh& mesh, const InflateOptions& options);

// The whole drawing as one layer: its alpha is the union of the layers', opaque wherever a body
// that fades paints, except the glows on top (`glow_on_top`, by part: lifted on their own).
Layer WholeDrawing(const Drawing& drawing, const std::vector<uint8_t>& glow_on_top);

// The object's grid: inside where some body is, crossings of the outline from the drawing's
// own alpha.
BodyGrid ObjectGrid(const std::vector<int>& owner, const LiftFrame& frame);

// Step 5 of the object model: the surface, less the twinned limbs, then each limb as a tube on
// both sides of the mid-plane. `body_index` numbers bodies in the order the cells meet them.
// `glow_on_top`: BodyPlan's (the outline is the drawing's without them).
void MeshObject(const Drawing& drawing, const LiftFrame& frame, const ObjectField& field,
                const std::vector<Limb>& limbs, const std::vector<uint8_t>& glow_on_top, float merge_tolerance,
                const std::function<int(int)>& body_index, Mesh& mesh);

// ---- parts_model.cc

// Steps 3-6 for one body (0-based part i) on its own: inflated under `shape`, its mid-surface
// attached to `front_so_far` (the front of what lies beneath, per lift grid point; kNoSurface
// where nothing), which it then raises to its own front; meshed and textured into `asset`.
void LiftBodyOnItsOwn(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame, const InflateOptions& options,
                      ShapePrior shape, float cap, float slab_half, int i, std::vector<float>& front_so_far,
                      LiftReport& rep, Asset3D& asset);

void LiftBodiesOnTheirOwn(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                          const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                          float slab_half, LiftReport& rep, Asset3D& asset);

// ---- limbs.cc

std::vector<Limb> FindLimbs(const std::vector<int>& owner, const BodyGrid& grid, const std::vector<float>& half,
                            const LiftFrame& frame);

// The one limb standing under the whole rest of the silhouette, if it is the only one that
// stands: a palm's trunk, a lamp's stem, a mushroom's stalk.
const Limb* FindStalk(const std::vector<Limb>& limbs);

// The limbs twinned on the far side: those attached at their top (legs). Limbs that stand on
// the ground are twinned only when the profile shows at least two (a deer's fore and hind legs,
// a table's two legs): a single one (a stalk, or a post beside a house) stands on the mid-plane.
// Upward limbs (ears, antlers, a fin on top, a guitar's neck, a bow's limbs) stay on it: twinned,
// they lost on the corpus' train packs, its validation packs and gt3d (docs/corpus.md).
std::vector<Limb> TwinnedLimbs(std::vector<Limb> limbs);

// ---- seal.cc

// Step 0: the drawing with its hairline cracks sealed, or nullopt where it has none. A crack is
// a pixel below half opacity with two different parts on top within `max_width_px` on its two
// sides along its row or its column (a gap a tracer leaves between two regions; a gap within
// one region's outline, as a scroll's curl, is the drawing's). It takes the colour and the part of the
// nearest such pixel, so that the object's grid, its outline and its textures run across it.
// Drawings with a part that fades (a glow) are left as they are. `sealed_pixels`: how many.
std::optional<Drawing> SealHairlineCracks(const Drawing& drawing, int max_width_px, int* sealed_pixels = nullptr);

// ---- object_model.cc

// Steps 3-6 of the object model: the owners, the object's half thickness, the surface (limbs
// twinned on the far side in profiles), the textures.
void LiftObjectSurface(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                       const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                       float slab_half, LiftReport& rep, Asset3D& asset);

}  // namespace svg360::lift_internal
