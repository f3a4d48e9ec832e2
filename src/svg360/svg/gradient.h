// The SVG input stage, part 5: a part's gradient fill as geometry (SVG 1.1 §13.2): its stops,
// spread method and line or circles in gradient space, and where gradient space lands on the
// input raster, so that every view can draw the part with a real gradient instead of flat bands
// (issue 40). What is not modelled (a gradient on a <use>, nested viewports, units other than
// user units and percentages) resolves to nothing and the part keeps its bands; BuildDrawing
// keeps a geometry only where it reproduces librsvg's own rendering of the element.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/svg/canvas.h"
#include "svg360/svg/document.h"
#include "svg360/svg/renderer.h"
#include "svg360/svg/style.h"
#include "svg360/svg/transform.h"

namespace svg360 {

struct GradientGeometry {
  enum class Type { kLinear, kRadial };
  enum class Spread { kPad, kReflect, kRepeat };
  struct Stop {
    double offset = 0;  // non-decreasing, in [0, 1]
    Rgb color;
    double alpha = 1;
  };
  Type type = Type::kLinear;
  Spread spread = Spread::kPad;
  double x1 = 0, y1 = 0, x2 = 1, y2 = 0;               // linear: the gradient vector
  double cx = 0.5, cy = 0.5, r = 0.5, fx = 0.5, fy = 0.5, fr = 0;  // radial: end and focal circles
  std::vector<Stop> stops;
  // Gradient space (gradientUnits and gradientTransform applied) to input-raster pixels.
  Affine2 to_raster;

  // The gradient's parameter t (before the spread method) at a point of gradient space: SVG's
  // linear projection, or the two-circle (focal) radial gradient as cairo draws it. NaN where
  // a radial gradient paints nothing.
  double Parameter(double gx, double gy) const;
  // Straight RGBA (0..255, unrounded) at parameter t: the spread method, then the stops
  // interpolated in sRGB.
  cv::Vec4d ColorAt(double t) const;
};

// The gradient geometry of `element`'s fill `fill` (as ResolveStyle gave it; its drawable id
// `id`), or nullopt with `why` set.
// `renderer` draws the input raster. For objectBoundingBox units the box is measured as librsvg
// uses it (cairo's user-space fill extents, wider than the shape's own box when the element is
// rotated): the element drawn with two probe gradients, ramps along the box's x and y, and the
// map from raster pixels to box units fitted to them by least squares.
std::optional<GradientGeometry> ResolveGradientGeometry(const Document& doc, const pugi::xml_node& element,
                                                        const Paint& fill, const std::string& id,
                                                        const SvgRenderer& renderer,
                                                        std::string& why);

// How well `geometry`, drawn at `opacity`, reproduces an element's own rendering `rgba` (straight
// RGBA placed at `roi` on the input raster), away from its edge (coverage eroded by a pixel,
// sampled at most 4096 times): the mean alpha difference (0..255), and the mean CIEDE2000 where
// the element is at least a quarter opaque.
struct GradientMatch {
  double mean_delta_e = 0;
  double mean_alpha_error = 0;
  int64_t pixels = 0;
};
GradientMatch MatchGradient(const GradientGeometry& geometry, double opacity, const cv::Mat& rgba, const cv::Rect& roi);

}  // namespace svg360
