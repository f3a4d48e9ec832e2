// SVG transforms (SVG 1.1 §7.4-7.6): the affine map type, transform lists, and where an
// element's user space lands on the root's user units and on the input raster.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <string_view>

#include "svg360/svg/canvas.h"

namespace svg360 {

// A 2D affine map as SVG's matrix(a b c d e f): x' = a x + c y + e, y' = b x + d y + f.
struct Affine2 {
  double a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;
  cv::Point2d Apply(double x, double y) const { return {a * x + c * y + e, b * x + d * y + f}; }
  // This map after `next` (SVG's transform list order: "A B" is A * B).
  Affine2 operator*(const Affine2& next) const;
  double Determinant() const { return a * d - b * c; }
  // The inverse; the caller checks Determinant() != 0.
  Affine2 Inverse() const;
  static Affine2 Translate(double x, double y) { return {1, 0, 0, 1, x, y}; }
  static Affine2 Scale(double sx, double sy) { return {sx, 0, 0, sy, 0, 0}; }
};

// A transform list (SVG 1.1 §7.6: matrix, translate, scale, rotate, skewX, skewY, separated by
// spaces or commas), or nullopt when it does not parse (librsvg then ignores it, and so do we).
std::optional<Affine2> ParseTransformList(std::string_view text);

// The map from the root's user units to the input raster's pixels.
Affine2 CanvasAffine(const CanvasTransform& canvas);

// An element's user space to the root's user units: the `transform`s of the element and of its
// ancestors, or nullopt with `why` set inside a nested viewport (<svg>, <symbol>), which this
// does not model.
std::optional<Affine2> ElementToRoot(const pugi::xml_node& element, std::string& why);

}  // namespace svg360
