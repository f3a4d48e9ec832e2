#include "svg360/pipeline/lottie.h"

#include <cmath>
#include <optional>

#include "svg360/svg/path_data.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

// Lottie's static (not animated) property: {"a": 0, "k": value}.
nlohmann::ordered_json Static(nlohmann::ordered_json value) { return {{"a", 0}, {"k", std::move(value)}}; }

double Rounded(double v) { return std::round(v * 1000.0) / 1000.0; }

// A colour as Lottie's [r, g, b, a] in 0..1.
nlohmann::ordered_json LottieColor(const Rgb& c) { return {Rounded(c.r / 255.0), Rounded(c.g / 255.0), Rounded(c.b / 255.0), 1}; }

// Maps the view's frame units (its SVG coordinates) to the composition's pixels.
// `local`, where set, maps those pixels on into a group's own space (a gradient part's).
struct PixelMap {
  PathFrame frame;
  std::optional<Affine2> local;
  nlohmann::ordered_json operator()(PathPoint p) const {
    cv::Point2d q((p.x - frame.origin_x) / frame.units_per_pixel, (p.y - frame.origin_y) / frame.units_per_pixel);
    if (local) q = local->Apply(q.x, q.y);
    return {Rounded(q.x), Rounded(q.y)};
  }
  nlohmann::ordered_json Tangent(PathPoint control, PathPoint vertex) const {
    cv::Point2d q((control.x - vertex.x) / frame.units_per_pixel, (control.y - vertex.y) / frame.units_per_pixel);
    if (local) q = {local->a * q.x + local->c * q.y, local->b * q.x + local->d * q.y};
    return {Rounded(q.x), Rounded(q.y)};
  }
};

// One contour as a Lottie path: vertices `v` with in (`i`) and out (`o`) tangents relative to
// them. A closed contour whose last segment ends on its start drops that duplicate vertex and
// gives its in-tangent to the first.
nlohmann::ordered_json LottiePath(const CubicContour& contour, const PixelMap& map) {
  std::vector<PathPoint> vertices{contour.start};
  std::vector<PathPoint> in_controls{contour.start}, out_controls;
  for (const CubicSegment& s : contour.segments) {
    out_controls.push_back(s.control1);
    vertices.push_back(s.end);
    in_controls.push_back(s.control2);
  }
  out_controls.push_back(vertices.back());
  const PathPoint& last = vertices.back();
  if (contour.closed && vertices.size() > 1 && std::abs(last.x - contour.start.x) < 1e-9 &&
      std::abs(last.y - contour.start.y) < 1e-9) {
    in_controls.front() = in_controls.back();
    vertices.pop_back();
    in_controls.pop_back();
    out_controls.pop_back();
  }
  nlohmann::ordered_json v = nlohmann::ordered_json::array(), i = nlohmann::ordered_json::array(), o = nlohmann::ordered_json::array();
  for (size_t k = 0; k < vertices.size(); ++k) {
    v.push_back(map(vertices[k]));
    i.push_back(map.Tangent(in_controls[k], vertices[k]));
    o.push_back(map.Tangent(out_controls[k], vertices[k]));
  }
  return {{"ty", "sh"}, {"ks", Static({{"i", i}, {"o", o}, {"v", v}, {"c", contour.closed}})}};
}

// The identity transform every group ends with.
nlohmann::ordered_json GroupTransform() {
  return {{"ty", "tr"},         {"p", Static({0, 0})}, {"a", Static({0, 0})}, {"s", Static({100, 100})},
          {"r", Static(0)},     {"o", Static(100)},    {"sk", Static(0)},     {"sa", Static(0)}};
}

// A group of the paths of `d` (one or more subpaths) followed by its paint.
nlohmann::ordered_json PaintedGroup(const std::string& name, const std::string& d, const PixelMap& map, nlohmann::ordered_json paint) {
  nlohmann::ordered_json items = nlohmann::ordered_json::array();
  for (const CubicContour& c : ParsePathData(d, "Lottie export")) {
    if (!c.segments.empty()) items.push_back(LottiePath(c, map));
  }
  items.push_back(std::move(paint));
  items.push_back(GroupTransform());
  return {{"ty", "gr"}, {"nm", name}, {"it", std::move(items)}};
}

// A group transform: translate(x, y) rotate(degrees) scale(sx, sy), as Lottie composes them.
nlohmann::ordered_json LottieTransform(cv::Point2d position, double degrees, cv::Point2d scale) {
  return {{"ty", "tr"},
          {"p", Static({Rounded(position.x), Rounded(position.y)})},
          {"a", Static({0, 0})},
          {"s", Static({Rounded(100 * scale.x), Rounded(100 * scale.y)})},
          {"r", Static(Rounded(degrees))},
          {"o", Static(100)},
          {"sk", Static(0)},
          {"sa", Static(0)}};
}

// Lottie's gradient fill ("gf") of a part's SVG gradient, exactly: Lottie gradients have no
// transform of their own, so the part's paths go into a group whose space is the gradient's
// (scaled to about a pixel a unit), the map to the composition's pixels split by SVD into an
// outer group's translation, rotation and scale and an inner group's rotation. Spread is pad.
nlohmann::ordered_json GradientGroup(const std::string& name, const std::string& d, const PixelMap& map,
                                     const GradientGeometry& g, double opacity) {
  const double k = 1.0 / map.frame.units_per_pixel;
  const Affine2 to_pixels = Affine2{k, 0, 0, k, -map.frame.origin_x * k, -map.frame.origin_y * k} * g.to_raster;
  const double unit = std::sqrt(std::abs(to_pixels.Determinant()));  // pixels per gradient unit
  const Affine2 local_to_pixels = to_pixels * Affine2::Scale(1 / unit, 1 / unit);
  cv::Matx22d linear(local_to_pixels.a, local_to_pixels.c, local_to_pixels.b, local_to_pixels.d);
  cv::Mat w, u, vt;
  cv::SVD::compute(cv::Mat(linear), w, u, vt);
  cv::Matx22d uu(u), vv(vt);
  double s1 = w.at<double>(0), s2 = w.at<double>(1);
  if (cv::determinant(uu) < 0) {  // a rotation times a reflection: the reflection goes to the scale
    uu(0, 1) = -uu(0, 1), uu(1, 1) = -uu(1, 1);
    s2 = -s2;
  }
  if (cv::determinant(vv) < 0) {
    vv(1, 0) = -vv(1, 0), vv(1, 1) = -vv(1, 1);
    s2 = -s2;
  }
  const double degrees = 180 / 3.14159265358979323846;
  PixelMap local = map;
  local.local = local_to_pixels.Inverse();
  auto point = [&](double x, double y) { return nlohmann::ordered_json{Rounded(x * unit), Rounded(y * unit)}; };
  nlohmann::ordered_json stops = nlohmann::ordered_json::array();
  bool translucent = false;
  for (const GradientGeometry::Stop& s : g.stops) {
    for (double v : {s.offset, s.color.r / 255.0, s.color.g / 255.0, s.color.b / 255.0}) stops.push_back(Rounded(v));
    translucent |= s.alpha < 0.999;
  }
  if (translucent)
    for (const GradientGeometry::Stop& s : g.stops)
      for (double v : {s.offset, s.alpha}) stops.push_back(Rounded(v));
  nlohmann::ordered_json fill = {{"ty", "gf"}, {"o", Static(Rounded(100 * opacity))}, {"r", 2},
                                 {"g", {{"p", g.stops.size()}, {"k", Static(stops)}}}};
  if (g.type == GradientGeometry::Type::kLinear) {
    fill["t"] = 1;
    fill["s"] = Static(point(g.x1, g.y1));
    fill["e"] = Static(point(g.x2, g.y2));
  } else {
    fill["t"] = 2;
    fill["s"] = Static(point(g.cx, g.cy));
    fill["e"] = Static(point(g.cx + g.r, g.cy));
    const double offset = std::hypot(g.fx - g.cx, g.fy - g.cy);
    const double highlight = g.r > 0 ? std::min(99.0, 100 * offset / g.r) : 0;
    fill["h"] = Static(Rounded(highlight));
    fill["a"] = Static(Rounded(highlight > 0 ? std::atan2(g.fy - g.cy, g.fx - g.cx) * degrees : 0));
  }
  nlohmann::ordered_json inner_items = nlohmann::ordered_json::array();
  for (const CubicContour& c : ParsePathData(d, "Lottie export"))
    if (!c.segments.empty()) inner_items.push_back(LottiePath(c, local));
  inner_items.push_back(std::move(fill));
  inner_items.push_back(LottieTransform({0, 0}, std::atan2(vv(1, 0), vv(0, 0)) * degrees, {1, 1}));
  nlohmann::ordered_json inner = {{"ty", "gr"}, {"nm", name}, {"it", std::move(inner_items)}};
  const cv::Point2d origin(local_to_pixels.e, local_to_pixels.f);
  nlohmann::ordered_json outer_items = nlohmann::ordered_json::array();
  outer_items.push_back(std::move(inner));
  outer_items.push_back(LottieTransform(origin, std::atan2(uu(1, 0), uu(0, 0)) * degrees, {s1, s2}));
  return {{"ty", "gr"}, {"nm", name}, {"it", std::move(outer_items)}};
}

// Lottie's line caps and joins: 1 butt/miter, 2 round, 3 square/bevel.
int LottieCap(const std::string& cap) { return cap == "butt" ? 1 : cap == "square" ? 3 : 2; }
int LottieJoin(const std::string& join) { return join == "miter" ? 1 : join == "bevel" ? 3 : 2; }

// The part's groups, top first: its strokes (drawn over its fills), then its colour layers.
nlohmann::ordered_json PartShapes(const PartVector& part, const PixelMap& map) {
  nlohmann::ordered_json shapes = nlohmann::ordered_json::array();
  for (size_t s = part.strokes.size(); s-- > 0;) {
    const StrokeLayer& stroke = part.strokes[s];
    std::string d;
    for (const std::string& sub : stroke.subpaths) d += sub + " ";
    const nlohmann::ordered_json paint = {{"ty", "st"},
                                  {"c", Static(LottieColor(stroke.color))},
                                  {"o", Static(Rounded(100 * stroke.opacity))},
                                  {"w", Static(Rounded(stroke.width / map.frame.units_per_pixel))},
                                  {"lc", LottieCap(stroke.linecap)},
                                  {"lj", LottieJoin(stroke.linejoin)},
                                  {"ml", 4}};
    shapes.push_back(PaintedGroup("stroke " + ToHex(stroke.color), d, map, paint));
  }
  for (size_t l = part.layers.size(); l-- > 0;) {
    const ColorLayer& layer = part.layers[l];
    std::string d;
    for (const Subpath& sub : layer.subpaths) d += sub.d;
    if (part.gradient_fill) {
      shapes.push_back(GradientGroup("gradient " + ToHex(layer.color), d, map, *part.gradient_fill, part.opacity));
      continue;
    }
    const nlohmann::ordered_json paint = {
        {"ty", "fl"}, {"c", Static(LottieColor(layer.color))}, {"o", Static(Rounded(100 * part.opacity))}, {"r", 2}};
    shapes.push_back(PaintedGroup("fill " + ToHex(layer.color), d, map, paint));
  }
  return shapes;
}

nlohmann::ordered_json ShapeLayer(int index, int frame, const Part& part, nlohmann::ordered_json shapes) {
  const nlohmann::ordered_json transform = {{"o", Static(100)}, {"r", Static(0)}, {"p", Static({0, 0, 0})},
                                    {"a", Static({0, 0, 0})}, {"s", Static({100, 100, 100})}};
  return {{"ty", 4},  {"ddd", 0}, {"ind", index},     {"nm", part.name.empty() ? part.id : part.name},
          {"cl", PartElementId(part.id)}, {"sr", 1}, {"ks", transform}, {"ao", 0},
          {"shapes", std::move(shapes)}, {"ip", frame}, {"op", frame + 1}, {"st", 0}, {"bm", 0}};
}

}  // namespace

void LottieOptions::Check() const { CheckOption(fps > 0 && fps <= 240, "--lottie-fps", "must be above 0 and at most 240"); }

nlohmann::ordered_json LottieAnimation(const std::vector<const VectorView*>& views, const std::vector<Part>& parts,
                               const std::string& name, const LottieOptions& options) {
  options.Check();
  if (views.empty()) throw InputError("Lottie export: no view to animate");
  const int size = views.front()->size;
  nlohmann::ordered_json layers = nlohmann::ordered_json::array();
  int index = 1;
  for (size_t k = 0; k < views.size(); ++k) {
    const VectorView& view = *views[k];
    if (view.size != size) throw InputError("Lottie export: the views differ in size");
    const PixelMap map{view.frame};
    // Lottie draws its first layer on top; the view's parts run back to front.
    for (size_t p = view.parts.size(); p-- > 0;) {
      const PartVector& part = view.parts[p];
      layers.push_back(ShapeLayer(index++, int(k), parts.at(part.label - 1), PartShapes(part, map)));
    }
  }
  return {{"v", "5.7.4"}, {"fr", options.fps}, {"ip", 0}, {"op", int(views.size())}, {"w", size}, {"h", size},
          {"nm", name}, {"ddd", 0}, {"assets", nlohmann::ordered_json::array()}, {"layers", std::move(layers)},
          {"markers", nlohmann::ordered_json::array()}};
}

void WriteLottie(const fs::path& path, const nlohmann::ordered_json& animation) {
  CheckOption(path.extension() == ".json", "--export-lottie", "must name a .json file");
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  WriteFileAtomic(path, animation.dump() + "\n");
}

}  // namespace svg360
