// Line icons (issue 18): drawings whose ink is mostly stroke (`fill="none"`, one stroke width,
// round caps: Tabler, Lucide, Feather, ...). The paper names open strokes as its limitation; this
// stage gives them their own path through the same lift, render and part ids:
//
//   1. SolidifyLines (input side): the regions the strokes enclose become filled bodies, lifted
//      like the parts of a fills drawing; strokes that enclose nothing stay strokes (decals on
//      the body they lie on, thin tubes where they stand free).
//   2. TraceLineView (per view): a line icon of the same object from that viewpoint — every
//      body's visible outline and silhouette, the carried lines as centre lines, creases where
//      the lifted surface folds — written as stroked centre-line paths with the input's stroke.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/render/view_render.h"
#include "svg360/svg/drawing.h"
#include "svg360/svg/path_data.h"
#include "svg360/vectorize/vectorize.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

// --style: how the input is drawn.
enum class DrawingStyle { kAuto, kFills, kLines };
inline constexpr EnumNames<DrawingStyle, 3> kDrawingStyleNames{{{DrawingStyle::kAuto, "auto"}, {DrawingStyle::kFills, "fills"}, {DrawingStyle::kLines, "lines"}}};
inline std::string ToString(DrawingStyle value) { return NameOf(kDrawingStyleNames, value); }

struct LineOptions {
  // auto (default): lines when at least `min_stroke_ink` of the drawing's ink comes from elements
  // that are stroked and not filled; fills / lines force the path.
  DrawingStyle style = DrawingStyle::kAuto;
  double min_stroke_ink = 0.5;
  // Enclosed regions smaller than this fraction of the stroke width squared are ink, not bodies
  // (the slivers where two strokes nearly touch). Default 0.05: the bowl of a small "D" (0.2 of
  // the square in Tabler's automatic-gearbox) is a body.
  double min_body_area_widths = 0.05;
  // Skeleton branches from a junction to a free end shorter than this many stroke widths are the
  // spurs a thick stroke's corners leave, not lines (default 0.3: the laces across Tabler's
  // american football stand 0.5 widths out of their seam and stay).
  double min_branch_widths = 0.3;
  // A crease is drawn where the surface normal turns by more than this many degrees between
  // pixels two apart on one body (default 50; 0 = no creases).
  double crease_degrees = 50;
  // Most distance (pixels) the vertices of a written centre line leave the traced one
  // (Douglas-Peucker; default 1.2). The line is written as smooth cubic Béziers through them,
  // which follow an arc closer than its chords do.
  double simplify_px = 1.2;
  // Traced lines are smoothed along their length with a Gaussian of this many stroke widths
  // (default 0.12): the facets of the lifted mesh's silhouette vanish under a stroke that wide.
  double smooth_widths = 0.12;

  void Check() const;
};

// What one part of the solidified drawing is to the line path.
enum class LineRole {
  kBody,   // a region the strokes enclose: drawn as its visible outline
  kDecal,  // a stroke lying on a body (a mane, an eye): drawn as its centre line
  kFree,   // a stroke standing free (steam, spokes, a tail): a thin tube, drawn as its centre line
  kFill,   // a filled element among the strokes (--style auto; a cart's wheels): drawn filled
};
inline constexpr EnumNames<LineRole, 4> kLineRoleNames{
    {{LineRole::kBody, "body"}, {LineRole::kDecal, "decal"}, {LineRole::kFree, "free"}, {LineRole::kFill, "fill"}}};
inline std::string ToString(LineRole value) { return NameOf(kLineRoleNames, value); }

// How every line of one part is stroked: the input element's stroke, as resolved.
struct LineStroke {
  Rgb color;
  double opacity = 1.0;
  double width = 1.0;  // user units of the input
  std::string linecap = "round", linejoin = "round";
};

struct LinePart {
  LineRole role = LineRole::kBody;
  int host = 0;  // kDecal: the label of the body it lies on
  LineStroke stroke;
  Rgb fill;                 // kFill: the element's fill colour
  double fill_opacity = 1;  // kFill
  std::string element;  // the input element whose strokes made it
};

// One stroked element of the input as view 0 writes it back (issue 40 §2, issue 36 §4: view 0
// is the input's own strokes): its outline in the root's user units (its transforms applied)
// and its stroke, the width in root user units too.
struct InputStroke {
  std::string element;  // the input element's id
  LineStroke stroke;
  std::vector<CubicContour> contours;
};

// What SolidifyLines found, kept for every view and the manifest.
struct LineDrawing {
  bool active = false;
  double stroke_ink = 0;       // fraction of the ink from stroke-only elements
  double width_px = 0;         // the stroke width in input raster pixels
  int input_paths = 0;         // stroked elements of the input (the paths view 0 should have)
  cv::Mat input_raster;        // the strokes as drawn (the solid drawing replaces the raster)
  std::vector<LinePart> parts;  // per part of the solidified drawing (label - 1)
  // Every stroked element, in paint order, when all of them can be written back exactly (no
  // dashes, clips, masks, filters, skews, non-scaling strokes, <use>, style sheets, filled and
  // stroked elements); empty, with `input_strokes_why` saying what stood in the way, when view 0
  // traces its lines like every other view.
  std::vector<InputStroke> input_strokes;
  std::string input_strokes_why;

  nlohmann::json ToJson() const;
};

// Fraction of the drawing's visible ink painted by elements that are stroked and not filled.
double StrokeInkFraction(const Drawing& drawing);
// Whether `drawing` takes the line path under `options` (auto: StrokeInkFraction).
bool UsesLinePath(const Drawing& drawing, const LineOptions& options);

// Replaces the drawing's parts, layers, raster, part map and palette by solid ones: one body per
// region the strokes enclose (grown to the strokes' centre lines, holes filled, outer bodies
// painted first), then one part per connected run of stroke that separates nothing (decal when a
// body holds it, free otherwise). With --style auto, an element that is filled and not stroked
// stays a filled part of its own (kFill: style belongs to each element, issue 40 §2). Part ids
// are those of the input element whose strokes made the part (suffixed -2, -3 where one element
// makes several). The document and canvas are kept.
LineDrawing SolidifyLines(Drawing& drawing, const LineOptions& options);

// One view as a line icon: per visible part, the centre lines it owns (a body its outline where
// it borders the background or a part behind it, and its creases; a decal or tube its skeleton),
// in `frame` units, stroked as the input. `pixels_per_unit`: the view's pixels per unit of its
// depth (the camera's scale), for the creases. The input's own view (yaw 0, pitch 0 of the
// built-in lift) with `lines.input_strokes` is the input's strokes instead, each cut where the
// part owning its centre line changes (the owner of the nearest traced line) and written in
// that part's group: the same drawing, the same part ids, no crease the input lacks.
VectorView TraceLineView(const ViewRender& view, const LineDrawing& lines, const LineOptions& options,
                         const PathFrame& frame, double pixels_per_unit);

// The centre lines of one stroke's pixels (CV_8U mask), in its pixel coordinates (pixel (x, y)
// centred at (x + 0.5, y + 0.5)): the Zhang-Suen skeleton as branches between ends and
// junctions, less the spurs shorter than `min_branch_px`, joined through junctions where two
// branches meet (through a sharp corner's apex: a stroke `width_px` wide forks before it). A dot
// is one point. What TraceLineView draws for decals and tubes.
std::vector<std::vector<cv::Point2f>> StrokeCentreLines(const cv::Mat& mask, double min_branch_px, double width_px);

}  // namespace svg360
