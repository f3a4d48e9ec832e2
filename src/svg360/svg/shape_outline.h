// The geometry of one basic shape or path (SVG 1.1 §8-9) as cubic contours in the element's own
// user space: what the line path's view 0 writes back as the input's own strokes.
#pragma once

#include <optional>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "svg360/svg/path_data.h"

namespace svg360 {

// The outline `element` strokes: path (its `d`, arcs included), rect (rounded corners as
// quarter-ellipse cubics), circle, ellipse, line, polyline, polygon, in the order and direction
// SVG 1.1 §9 gives them. Nullopt with `why` set for any other element, for geometry given in
// units other than user units or px (%, em, mm: the viewport would be needed), and for path
// data that does not parse. An empty list: the element draws nothing (a zero-sized rect).
std::optional<std::vector<CubicContour>> ShapeOutline(const pugi::xml_node& element, std::string& why);

}  // namespace svg360
