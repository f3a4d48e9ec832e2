// Shape priors for the lift (issue 10): how deep a body is, given its outline.
//   inflate  depth follows local width (Poisson inflation): profiles of animals, vehicles;
//   revolve  a surface of revolution about the drawing's vertical axis: each row's extent is a
//            circle's diameter (cups, apples, burgers, bottles);
//   extrude  a slab of constant thickness with an optional bevel (signs, logos, gates).
// `auto` picks one per drawing from measurable cues (ChooseShape) and, for a revolved drawing,
// revolves only the bodies that are symmetric about its axis (a teapot's spout stays inflated).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "svg360/svg/drawing.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

//   round    the union of the outline's inscribed balls: every cross-section a circle, so a tube
//            is as deep as it is wide and a disk a sphere (profiles of animals, vehicles).
enum class ShapePrior { kAuto, kInflate, kRevolve, kExtrude, kRound };
inline constexpr EnumNames<ShapePrior, 5> kShapePriorNames{{{ShapePrior::kAuto, "auto"}, {ShapePrior::kInflate, "inflate"}, {ShapePrior::kRevolve, "revolve"}, {ShapePrior::kExtrude, "extrude"}, {ShapePrior::kRound, "round"}}};
inline std::string ToString(ShapePrior value) { return NameOf(kShapePriorNames, value); }

// What ChooseShape looks at, all in [0, 1] but the aspect.
struct ShapeCues {
  // IoU of the silhouette (alpha >= 0.5) with its mirror image about the best vertical line
  // within 20 % of its bounding box's width of the box's centre (a crank beside a well, a handle
  // beside a mug moves the centre off the object's axis).
  double mirror_symmetry = 0;
  // The same about the box's centre line: a long drawing symmetric only once its axis moves (a
  // tank's hull with its gun out to one side) is a profile, a couch is symmetric about its centre.
  double centred_mirror_symmetry = 0;
  // Horizontal bands, as in a burger or a cake: over the bodies (parts that are not decals),
  // area-weighted, 0 for a body not mirror symmetric (IoU < 0.8) about the vertical line through
  // the centre of the silhouette's bounding box, else the
  // mean over its rows of its extent / the silhouette's extent in that row.
  double symmetric_bands = 0;
  // Share of the silhouette's outline on straight runs (polygon edges longer than 1/10 of the
  // bounding box diagonal that the outline follows within 0.3 % of that diagonal).
  double straight_outline = 0;
  // Share of the foreground painted in the single most common colour.
  double dominant_color = 0;
  // Silhouette area over its convex hull's (1 = convex) and over its bounding box's (1 = a
  // rectangle): a convex outline that does not fill its box is a rounded solid, not a box.
  double convexity = 0;
  double box_fill = 0;
  // IoU of the silhouette with itself turned a quarter about its bounding box's centre: near 1
  // for a disc, a ring or a regular polygon seen along its axis (a plate, a wheel, a cut coconut),
  // which revolving about the vertical axis would make a ball.
  double quarter_turn_symmetry = 0;
  // The silhouette's bounding box width over its height (not in [0, 1]): a vehicle seen from the
  // side is long and low.
  double aspect = 0;
  // A line icon (Drawing::solidified_lines): its straight runs are drawn straight on purpose, so
  // a convex polygon is a box, not a rounded solid, and a boxy profile is a box on wheels.
  bool drawn_as_lines = false;
  nlohmann::json ToJson() const;
};
ShapeCues MeasureShapeCues(const Drawing& drawing, const std::vector<int>& decal_root);

// The rule, in order (thresholds set on the dev set's hand-made table, tests/data/dev_shapes.tsv):
// straight_outline >= 0.7 -> extrude; mirror_symmetry >= 0.87 and symmetric_bands >= 0.8 ->
// revolve; straight_outline >= 0.4 and mirror_symmetry >= 0.85 -> extrude; else inflate.
// `reason` says which cue decided.
ShapePrior ChooseShape(const ShapeCues& cues, std::string* reason = nullptr);

// The object depth model's rule (issue 16), from the drawing's cues, in order: a long, compact
// profile (IsLongCompactProfile: a vehicle seen side-on) is a box; a mirror-symmetric
// drawing is seen from the front: with a straight outline it is a box (extrude) unless it is
// convex without filling its box (a half coconut: a rounded solid) or, filled, sparse (box fill
// < kSparseBoxFill: revolved run by run); with symmetric horizontal
// bands (a burger, a cake) it is revolved, unless its outline is as symmetric under a quarter
// turn (>= 0.9: a disc seen face on, whose depth revolving would make its width); a rounded
// solid or such a disc is inflated; any other frontal drawing (curved, no bands: a double axe,
// a trophy) is round, so each part is as deep as it is wide; any other profile is round (a torso
// as deep as it is tall, legs as deep as they are wide). The rules were set on the 20 gt3d models
// (docs/lift.md says how, and what each gained). LiftObjectSurface may still revolve a profile
// standing on a single stalk (a tree).
ShapePrior ChooseObjectShape(const ShapeCues& cues, std::string* reason = nullptr);
// The mirror symmetry at or above which a drawing is taken as seen from the front.
inline constexpr double kFrontalSymmetry = 0.85;
// A profile at least this much wider than tall may be a long vehicle side-on (a tank, a train, a
// bus). 2.0: long enough for a tank, not for a car or an SUV, which a box 1.5 times their height
// deep would make deeper than they are long (docs/lift.md).
inline constexpr double kLongProfileAspect = 2.0;
// A filled frontal drawing with a straight outline that fills less of its box than this (a
// stool, a table, a lamp on its stand, a dock, a potion) is revolved, each run along a row about
// its own centre, rather than made one box: its parts want depths of their own, as wide as each
// is. Chosen on the corpus' train packs under gt3d's floor (docs/corpus.md); line icons keep
// their box (the corpus has none; their rules were set on a table of Lucide icons, docs/lift.md).
inline constexpr double kSparseBoxFill = 0.7;
// A profile standing on one stalk is revolved (a tree) only up to this aspect (width over
// height): the train packs' trees and lamps reach 1.03, their long animals on a fin start at 1.68.
inline constexpr double kMaxStalkAspect = 1.5;
// A profile (centred mirror symmetry < kFrontalSymmetry), long (aspect >= kLongProfileAspect)
// and compact (box fill >= 0.6, convexity >= 0.75): a vehicle seen side-on, whose depth follows
// its height, not its local width. Tested before the frontal rules.
bool IsLongCompactProfile(const ShapeCues& cues);
// A straight-edged outline (straight outline >= 0.6) that fills its box (box fill >= 0.7) and is
// not long (aspect < kLongProfileAspect): a house or a cabinet seen from the front, even where a
// detail (a chimney, a handle) breaks its mirror symmetry (docs/lift.md).
bool IsBoxFront(const ShapeCues& cues);
// A line icon's short boxy profile (drawn_as_lines, centred mirror symmetry < kFrontalSymmetry,
// aspect in [1.1, kLongProfileAspect), box fill >= 0.6, convexity >= 0.75, straight outline >=
// 0.4): a truck, a caravan, an ambulance side-on, a box on wheels kShortProfileBoxDepth of its
// length deep. Thresholds chosen on a hand-made table of 83 Lucide icons (docs/lift.md); filled
// drawings are left out: their cues do not tell a lorry from an elephant.
bool IsShortBoxyLineProfile(const ShapeCues& cues);
inline constexpr double kShortProfileBoxDepth = 0.5;
// Seen side-on: a long compact profile, a short boxy line profile, or not mirror symmetric about
// any near-central axis and not a box front.
bool IsProfile(const ShapeCues& cues);

// A layer's mask (alpha >= 0.5) on the full raster of `size`.
cv::Mat LayerMaskOnRaster(const Layer& layer, cv::Size size);

// Mirror IoU of `mask` (CV_8U) about the vertical line x = axis (continuous pixel coordinates).
double MirrorIou(const cv::Mat& mask, double axis);

}  // namespace svg360
