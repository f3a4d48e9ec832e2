#include "svg360/pipeline/lottie.h"

#include <cmath>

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
struct PixelMap {
  PathFrame frame;
  nlohmann::ordered_json operator()(PathPoint p) const {
    return {Rounded((p.x - frame.origin_x) / frame.units_per_pixel), Rounded((p.y - frame.origin_y) / frame.units_per_pixel)};
  }
  nlohmann::ordered_json Tangent(PathPoint control, PathPoint vertex) const {
    return {Rounded((control.x - vertex.x) / frame.units_per_pixel), Rounded((control.y - vertex.y) / frame.units_per_pixel)};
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
