// The SVG input stage, part 2: resolve the paint of an element as SVG/CSS do — presentation
// attributes, the `style` attribute (which wins), inheritance from ancestors, `inherit`,
// `currentColor`, and gradients (their stop colours, following href chains).
//
// Not handled: <style> sheets with selectors. Parts whose fill cannot be resolved fall back to
// the colour measured on their rendered layer (see drawing.h).
#pragma once

#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/svg/document.h"

namespace svg360 {

struct Paint {
  enum class Kind { kNone, kColor, kGradient, kUnresolved };
  Kind kind = Kind::kNone;
  Rgb color;                       // kColor
  double alpha = 1.0;              // kColor: alpha of the colour itself (rgba(), #rrggbbaa)
  std::vector<Rgb> stops;          // kGradient: stop colours in offset order
  std::vector<double> stop_alpha;  // kGradient: stop-opacity per stop
  std::string gradient_id;         // kGradient
};

struct ComputedStyle {
  Paint fill;    // initial value: black
  Paint stroke;  // initial value: none
  double fill_opacity = 1.0;
  double stroke_opacity = 1.0;
  double stroke_width = 1.0;
  // Product of `opacity` over the element and its ancestors (opacity is not inherited but
  // composes through groups).
  double opacity = 1.0;
  std::string fill_rule = "nonzero";
  // Inherited like the paints; their initial values are SVG's.
  std::string stroke_linecap = "butt";    // butt | round | square
  std::string stroke_linejoin = "miter";  // miter | round | bevel | arcs | miter-clip
  Rgb color{0, 0, 0};  // the `color` property, for currentColor
};

// One <stop> of a gradient: its offset (clamped to [0, 1]; percentages allowed), stop-color and
// stop-opacity (times the colour's own alpha), from its attributes and style.
struct GradientStopStyle {
  double offset = 0;
  Rgb color{0, 0, 0};
  double alpha = 1.0;
};
GradientStopStyle ResolveStop(const pugi::xml_node& stop);

// One element's own declaration of `property` (its style attribute, else its presentation
// attribute), trimmed; "" when it declares none. For properties ResolveStyle does not model
// (stroke-dasharray, clip-path, filter, ...), to tell where a drawing uses them.
std::string DeclaredProperty(const pugi::xml_node& node, std::string_view property);

// Computed style of `node` in `doc`. For a <use>, the referenced element's own declarations are
// applied on top of the <use>'s context, as the shadow tree of SVG 2 does.
ComputedStyle ResolveStyle(const Document& doc, const pugi::xml_node& node);

}  // namespace svg360
