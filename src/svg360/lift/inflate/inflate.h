// The embedded lifter: layered Poisson inflation of the SVG's own parts into a closed, labelled
// 3D asset (the CPU stand-in for SVG360 §3.1's TRELLIS lift).
//
//  0. a box's hairline cracks between regions (a tracer's gaps) sealed (SealHairlineCracks);
//  1. full mask of every part (its own layer, also where later parts hide it);
//  2. decal or body: a part >= 95 % inside one earlier part is a decal painted on that part's
//     root body (and on any body painted between them that it lies over, where it lies over
//     it, so the front view keeps it); any other part is a body;
// Depth model "object" (default, issue 16): steps 3-5 are one surface over the whole silhouette
// (see DepthModel); depth model "parts" does them body by body:
//  3. inflate each body: solve  lap(h) = -4  inside its mask with h = 0 on the boundary
//     (Baran & Lehtinen, "Notes on inflating curves"; Monster Mash), z = kappa * sqrt(h);
//  4. depth order from paint order: each body's mid-surface is attached (harmonically) to the
//     front surface of the earlier bodies it overlaps, so later parts are in front;
//  5. closed mesh per body: front sheet mid + z and back sheet mid - z sharing the contour;
//  6. colour: textures from the body's layer composited with its decals (exactly the input's
//     pixels); back = the same design (mirrored when seen from behind) or the base fill.
#pragma once

#include <nlohmann/json.hpp>
#include <map>
#include <string>
#include <vector>

#include "svg360/lift/asset.h"
#include "svg360/lift/inflate/depth_prior.h"
#include "svg360/lift/inflate/shape.h"
#include "svg360/svg/drawing.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

enum class BackMode {
  kMirror,  // back sheet shows the front design: seen from behind it is mirrored (profiles)
  kBase,    // back sheet shows the body's own fill without decals (faces, fronts)
};
inline constexpr EnumNames<BackMode, 2> kBackModeNames{{{BackMode::kMirror, "mirror"}, {BackMode::kBase, "base"}}};
inline std::string ToString(BackMode value) { return NameOf(kBackModeNames, value); }

// How deep the object is and how its parts share that depth (issue 16).
enum class DepthModel {
  // One closed surface over the drawing's whole silhouette: the shape prior sets one half
  // thickness field for the object, each body is the piece of that surface where it is the top
  // layer; adjacent parts share their depth range, and nothing hidden in the drawing is made up.
  kObject,
  // Each body inflated on its own full mask, its mid-surface attached to the front of the bodies
  // painted before it (the lift before issue 16).
  kParts,
};
inline constexpr EnumNames<DepthModel, 2> kDepthModelNames{{{DepthModel::kObject, "object"}, {DepthModel::kParts, "parts"}}};
inline std::string ToString(DepthModel value) { return NameOf(kDepthModelNames, value); }

struct InflateOptions {
  // kappa in z = kappa * sqrt(h): 1 turns a disk into a hemisphere. Default 1.0: round toys,
  // not balloons (how it was chosen: docs/lift.md).
  double depth = 1.0;
  // Soft cap of a body's half thickness, as a fraction of the drawing's longest side
  // (z -> cap * tanh(z / cap)). Default 0.25: a wide body (a car) does not become a barrel.
  double max_half_thickness = 0.25;
  // A part whose mask lies at least this much inside one earlier part is a decal. Default 0.95.
  double decal_inside = 0.95;
  // Grid spacing for the Poisson solve and the mesh, in raster pixels; 0 = automatic
  // (size / 256, at least 1: 2 px at 512). Smaller is smoother and slower.
  int grid_px = 0;
  // Object model: grid cells merge into blocks of up to 8 x 8 where one body owns them and the
  // surface departs from the merged block's by at most this, in raster pixels (depth); 0 = the
  // full grid everywhere. Default 0.25 px, below what a view's antialiasing shows (about a third
  // of the full grid's triangles; docs/lift.md).
  double merge_tolerance_px = 0.25;
  BackMode back = BackMode::kMirror;
  // Default object: one surface brings the side views to the object's depth (docs/lift.md).
  DepthModel depth_model = DepthModel::kObject;
  // Object model, extrude (a box seen from the front): its depth as a fraction of a mean of the
  // width and height of the silhouette's bounding box (weighted by box_depth_height_weight). A
  // furniture or building front is deeper than its smaller side (a tall tower, a long couch).
  // Default 0.5 (how it was chosen: docs/lift.md).
  double box_depth = 0.5;
  // Object model, extrude seen from the front: how much of the box's depth follows its height
  // rather than its width, the exponent e of depth = box_depth x width^(1-e) x height^e (0.5 is
  // the geometric mean; 0 a fraction of the width, 1 of the height). Default 0.3: the corpus'
  // frontal boxes are about 0.56 as deep as wide whatever their aspect, so a long couch is
  // deeper and a tall tower shallower than the geometric mean makes them (fitted on the train
  // packs: docs/corpus.md).
  double box_depth_height_weight = 0.3;
  // Object model, extrude: the box's bevel width as a fraction of its depth. Default 0.05: a
  // wide bevel turns every part of the front shorter than it (a roof, a drawer) into a lens seen
  // from the side; thin parts (a pedestal, legs, a gate's posts) keep a rod's depth anyway
  // (kThinPartRadius, kFrontThinPartRadius).
  double box_bevel = 0.05;
  // Object model, extrude of a profile (mirror symmetry < 0.85, as a vehicle seen side-on): the
  // box's depth as a fraction of the silhouette's height, and its bevel as a fraction of that
  // depth. Defaults 1.5 and 0.05 (a wide bevel turns the box into a lens side-on; docs/lift.md).
  double profile_box_depth = 1.5;
  double profile_box_bevel = 0.05;
  // Object model, every prior but revolve (whose side view is its front by construction): the
  // most the lifted object's side silhouette (its widest depth in every row, summed) may cover,
  // as a fraction of the drawing's silhouette; a deeper lift is scaled in depth to it. A drawing
  // shows its object from the side that shows most of it (icons draw a fish, a sword, a sign
  // from the side that tells it; the corpus' cases face their largest side to the camera), so
  // turned a quarter it shows no more. Default 1.0, fitted leave-pack-out on the corpus' train
  // packs (docs/corpus.md: 0.4, set on gt3d's round models, made every stick and bottle too thin);
  // 0 = no cap.
  double max_side_area = 1.0;
  // Object model, profiles (mirror symmetry < 0.85): thin limbs hanging below the body (legs)
  // get a twin on the far side of the mid-plane, so a deer seen from the front stands on four
  // legs; upward limbs (ears, antlers) stay on it (TwinnedLimbs). Default on.
  bool far_side_twins = true;
  // Shape prior of every body (see shape.h). Default auto: chosen from the drawing's cues.
  ShapePrior shape = ShapePrior::kAuto;
  // Per-part overrides, by part id (--part-shape ID=revolve); they win over `shape`.
  std::vector<std::pair<std::string, ShapePrior>> part_shapes;
  // Per-part thickness, by part id (--part-depth ID=S): that body's half thickness x S, in
  // (0, 8]; what is painted on it follows. A part the lift paints on another (a decal) takes
  // none: its body's depth is the one to change.
  std::vector<std::pair<std::string, double>> part_depths;
  // Parts made stickers, by part id (--part-flat ID): painted on the part under it (the one it
  // overlaps most among those painted before it) instead of being a body of its own. Where it
  // reaches past that part it is cut to it.
  std::vector<std::string> flat_parts;
  // The whole object's depth x S (--depth-scale), after every other rule: every vertex's z about
  // the drawing's plane. Default 1; in (0, 8].
  double depth_scale = 1.0;
  // The depth the drawing's name says it has (depth_prior.h: a table of words fitted on the
  // corpus' train packs; the name is its <title>, aria-label or file name), applied with
  // depth_scale where the shape is --shape auto in the object model. Default on; off =
  // --no-depth-prior.
  bool depth_prior = true;
  // Extrude: slab thickness as a fraction of the drawing's longest side (default 0.12) and the
  // bevel width as a fraction of the thickness (default 0.25; 0 = sharp edges).
  double thickness = 0.12;
  double bevel = 0.25;
  // The yaw the drawing shows its object from (--drawing-yaw, degrees in [-180, 180]; 30: a
  // three-quarter icon). The lift reads the drawing as the object's side seen square-on; with D
  // set, that side's width is unfolded (by up to 2: 1 / |cos D| for a flat object, less for a
  // deep one, so that turned it is as wide at yaw 0 as the drawing) and the object is turned by
  // -D about the up axis, so that view 0 shows it from yaw D again. A revolved drawing is left
  // as it is (the same from every yaw). Default 0.
  double drawing_yaw = 0;
  // Where the drawing is lifted as a box (extrude), gaps between two regions up to this wide
  // (pixels at a 512 px drawing, scaled with its size), which tracers leave between regions that
  // touch, are sealed before the lift with the nearest region's colour, so a house traced slat
  // by slat is one box, not a stack of slabs bevelled at every gap (docs/corpus.md). Default 4;
  // 0 = off.
  double seal_cracks_px = 4;
  // Most triangles the lifted mesh may have; more is refused (default 5 000 000).
  int64_t max_triangles = 5000000;

  void Check() const;
  nlohmann::json ToJson() const;
};

// What the lift decided, for the manifest and the debug dump.
struct LiftReport {
  struct Entry {
    int label = 0;
    std::string role;  // "body" | "decal"
    int parent = 0;    // decal: the root body's label
    int triangles = 0;
    float max_half_thickness = 0;  // object units
    ShapePrior shape = ShapePrior::kInflate;  // bodies: the prior that made them
    float depth_scale = 1;  // bodies: --part-depth
    bool flat = false;      // made a decal by --part-flat
  };
  std::vector<Entry> parts;
  DepthModel depth_model = DepthModel::kObject;
  int far_side_twins = 0;  // limbs twinned on the far side (object model)
  ShapePrior shape = ShapePrior::kInflate;  // the drawing's prior (auto resolved)
  std::string shape_reason;                 // "--shape revolve" or the cue that decided
  ShapeCues cues;
  // Object model: the side silhouette's area over the drawing's before the cap
  // (InflateOptions::max_side_area), and the depth scale the cap applied (1 = none).
  double side_over_front_area = 0, side_area_scale = 1;
  DepthPrior depth_prior;  // the fitted depth factor (1 with --no-depth-prior)
  int sealed_crack_pixels = 0;  // step 0: a box's crack pixels sealed (SealHairlineCracks)
  double seconds_layers = 0, seconds_solve = 0, seconds_mesh = 0;
  nlohmann::json ToJson() const;
};

nlohmann::json DepthPriorJson(const DepthPrior& prior);

Asset3D InflateDrawing(const Drawing& drawing, const InflateOptions& options, LiftReport* report = nullptr);

// Step 2 alone: for each part (paint order), the label of the root body it is painted on, or 0
// when it is a body itself.
// `flat` (0-based part indices, --part-flat) are decals of the earlier part they overlap most
// whatever the fraction; one that overlaps no earlier part is an InputError.
std::vector<int> ClassifyDecals(const Drawing& drawing, double inside_fraction, const std::vector<int>& flat = {});

// Step 6 alone: the texture of one body (its layer composited with its decals in paint order),
// leaving out each decal in `hidden` (label -> mask in the decal's layer roi) where it is masked.
BodyTexture ComposeBodyTexture(const Drawing& drawing, int body_label, const std::vector<int>& members,
                               BackMode back,
                               const std::map<int, cv::Mat>& hidden = {});

}  // namespace svg360
