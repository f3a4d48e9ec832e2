#include "svg360/pipeline/view_canvas.h"
#include "svg360/vectorize/view_svg.h"

#include <cmath>
#include <cstdlib>

namespace svg360 {

namespace {

// "24", "24px", "1.5in", "10mm": the number and its unit; nothing for "100%" or garbage.
bool SplitLength(const std::string& text, double* value, std::string* unit) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(*value) || *value <= 0) return false;
  *unit = std::string(end);
  static const char* kUnits[] = {"", "px", "pt", "pc", "mm", "cm", "in", "em", "ex", "Q"};
  for (const char* u : kUnits) {
    if (*unit == u) return true;
  }
  return false;
}

std::string Grown(const std::string& attribute, double factor) {
  double value = 0;
  std::string unit;
  if (!SplitLength(attribute, &value, &unit)) return "";
  return FormatNumber(value * factor, 4) + unit;
}

}  // namespace

PathFrame UserUnitFrame(const CanvasTransform& input, const Asset3D& asset) {
  const double k = asset.scale / asset.size;
  PathFrame frame;
  frame.units_per_pixel = 1.0 / (k * input.scale);
  frame.origin_x = input.view_x + (asset.input_center.x() - asset.center.x() / k - input.offset_x) / input.scale;
  frame.origin_y = input.view_y + (asset.input_center.y() - asset.center.y() / k - input.offset_y) / input.scale;
  return frame;
}

SvgSize GrownSvgSize(const Document& doc, const PathFrame& frame, int view_size) {
  const pugi::xml_node root = doc.xml().document_element();
  const double side = view_size * frame.units_per_pixel;
  return {Grown(root.attribute("width").value(), side / doc.view_width),
          Grown(root.attribute("height").value(), side / doc.view_height)};
}

cv::Rect2d InputCanvasInView(const Document& doc, const CanvasTransform& input, const Asset3D& asset) {
  const double k = asset.scale / asset.size;
  const double x = asset.center.x() + k * (input.offset_x - asset.input_center.x());
  const double y = asset.center.y() + k * (input.offset_y - asset.input_center.y());
  return {x, y, k * input.scale * doc.view_width, k * input.scale * doc.view_height};
}

}  // namespace svg360
