#include "svg360/svg/shape_outline.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "svg360/svg/document.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {

// A geometry attribute in user units ("12", "12px"); `fallback` when absent; nullopt when it is
// given in another unit or is not a number.
std::optional<double> UserLength(const pugi::xml_node& node, const char* name, double fallback, std::string& why) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) return fallback;
  const char* text = a.value();
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) ++end;
  if (end == text || !std::isfinite(v) || (*end != '\0' && std::string(end) != "px")) {
    why = "<" + LocalName(node) + "> " + name + "=\"" + text + "\" is not in user units";
    return std::nullopt;
  }
  return v;
}

PathPoint At(double x, double y) { return {x, y}; }
CubicSegment LineTo(PathPoint from, PathPoint to) { return {from, to, to}; }

// A quarter of an ellipse about `centre` from the point at angle `a` (multiples of 90 degrees,
// y down) to the next, clockwise on screen: handles 4/3 tan(pi / 8) of the radii.
CubicSegment QuarterTurn(PathPoint centre, double rx, double ry, int quarter) {
  constexpr double k = 0.5522847498307936;
  const double a = quarter * M_PI / 2, b = a + M_PI / 2;
  const double ca = std::round(std::cos(a)), sa = std::round(std::sin(a)), cb = std::round(std::cos(b)), sb = std::round(std::sin(b));
  const PathPoint p0 = At(centre.x + rx * ca, centre.y + ry * sa), p3 = At(centre.x + rx * cb, centre.y + ry * sb);
  return {At(p0.x - k * rx * sa, p0.y + k * ry * ca), At(p3.x + k * rx * sb, p3.y - k * ry * cb), p3};
}

// An ellipse from (cx + rx, cy), clockwise on screen (SVG 1.1 §9.3-9.4).
std::vector<CubicContour> EllipseOutline(double cx, double cy, double rx, double ry) {
  if (rx <= 0 || ry <= 0) return {};
  CubicContour c{At(cx + rx, cy), {}, true};
  for (int q = 0; q < 4; ++q) c.segments.push_back(QuarterTurn({cx, cy}, rx, ry, q));
  return {c};
}

// A rect from (x + rx, y), clockwise, its corners quarter ellipses (SVG 1.1 §9.2: a missing
// radius takes the other's value, each is clamped to half the side).
std::vector<CubicContour> RectOutline(double x, double y, double w, double h, std::optional<double> rx, std::optional<double> ry) {
  if (w <= 0 || h <= 0) return {};
  double r_x = rx.value_or(ry.value_or(0)), r_y = ry.value_or(rx.value_or(0));
  r_x = std::clamp(r_x, 0.0, w / 2), r_y = std::clamp(r_y, 0.0, h / 2);
  CubicContour c{At(x + r_x, y), {}, true};
  auto line = [&](PathPoint to) {
    const PathPoint from = c.segments.empty() ? c.start : c.segments.back().end;
    if (from.x != to.x || from.y != to.y) c.segments.push_back(LineTo(from, to));
  };
  const bool round = r_x > 0 && r_y > 0;
  line(At(x + w - r_x, y));
  if (round) c.segments.push_back(QuarterTurn({x + w - r_x, y + r_y}, r_x, r_y, 3));
  line(At(x + w, y + h - r_y));
  if (round) c.segments.push_back(QuarterTurn({x + w - r_x, y + h - r_y}, r_x, r_y, 0));
  line(At(x + r_x, y + h));
  if (round) c.segments.push_back(QuarterTurn({x + r_x, y + h - r_y}, r_x, r_y, 1));
  line(At(x, y + r_y));
  if (round) c.segments.push_back(QuarterTurn({x + r_x, y + r_y}, r_x, r_y, 2));
  return {c};
}

// polyline / polygon `points`: pairs of numbers. A list in error (an odd count, a stray
// character) draws nothing, as librsvg does.
std::vector<CubicContour> PointsOutline(const pugi::xml_node& node, bool closed) {
  std::vector<double> numbers;
  const char* p = node.attribute("points").value();
  while (*p) {
    while (*p == ' ' || *p == ',' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) return {};
    numbers.push_back(v);
    p = end;
  }
  if (numbers.size() < 2 || numbers.size() % 2) return {};
  CubicContour c{At(numbers[0], numbers[1]), {}, closed};
  for (size_t i = 2; i + 1 < numbers.size(); i += 2) {
    const PathPoint from = c.segments.empty() ? c.start : c.segments.back().end;
    c.segments.push_back(LineTo(from, At(numbers[i], numbers[i + 1])));
  }
  return {c};
}

}  // namespace

std::optional<std::vector<CubicContour>> ShapeOutline(const pugi::xml_node& element, std::string& why) {
  const std::string tag = LocalName(element);
  auto len = [&](const char* name, double fallback = 0) { return UserLength(element, name, fallback, why); };
  if (tag == "path") {
    try {
      return ParsePathData(element.attribute("d").value(), "<path>");
    } catch (const InputError& e) {
      why = e.what();
      return std::nullopt;
    }
  }
  if (tag == "circle") {
    const auto cx = len("cx"), cy = len("cy"), r = len("r");
    if (!cx || !cy || !r) return std::nullopt;
    return EllipseOutline(*cx, *cy, *r, *r);
  }
  if (tag == "ellipse") {
    const auto cx = len("cx"), cy = len("cy");
    // SVG 2's rx / ry "auto": the other's value.
    const bool auto_x = !element.attribute("rx") || std::string(element.attribute("rx").value()) == "auto";
    const bool auto_y = !element.attribute("ry") || std::string(element.attribute("ry").value()) == "auto";
    const auto rx = auto_x ? std::optional<double>(0) : len("rx"), ry = auto_y ? std::optional<double>(0) : len("ry");
    if (!cx || !cy || !rx || !ry) return std::nullopt;
    return EllipseOutline(*cx, *cy, auto_x ? *ry : *rx, auto_y ? *rx : *ry);
  }
  if (tag == "rect") {
    const auto x = len("x"), y = len("y"), w = len("width"), h = len("height");
    if (!x || !y || !w || !h) return std::nullopt;
    std::optional<double> rx, ry;
    if (element.attribute("rx") && std::string(element.attribute("rx").value()) != "auto")
      if (!(rx = len("rx"))) return std::nullopt;
    if (element.attribute("ry") && std::string(element.attribute("ry").value()) != "auto")
      if (!(ry = len("ry"))) return std::nullopt;
    if (rx && *rx < 0) rx.reset();  // a negative radius is an error: ignored
    if (ry && *ry < 0) ry.reset();
    return RectOutline(*x, *y, *w, *h, rx, ry);
  }
  if (tag == "line") {
    const auto x1 = len("x1"), y1 = len("y1"), x2 = len("x2"), y2 = len("y2");
    if (!x1 || !y1 || !x2 || !y2) return std::nullopt;
    return std::vector<CubicContour>{{At(*x1, *y1), {LineTo(At(*x1, *y1), At(*x2, *y2))}, false}};
  }
  if (tag == "polyline" || tag == "polygon") return PointsOutline(element, tag == "polygon");
  why = "<" + tag + "> has no outline of its own";
  return std::nullopt;
}

}  // namespace svg360
