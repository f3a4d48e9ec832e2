#include "svg360/vectorize/view_svg.h"

#include <cctype>
#include <sstream>

#include "svg360/util/text.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

std::string PartElementId(const std::string& part_id) {
  std::string out = "part-";
  for (char c : part_id) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out;
}

namespace {

// "matrix(a b c d e f)", six decimals.
std::string MatrixText(const Affine2& m) {
  std::string out = "matrix(";
  for (double v : {m.a, m.b, m.c, m.d, m.e, m.f}) out += (out.size() > 7 ? " " : "") + FormatNumber(v, 6);
  return out + ")";
}

// The part's gradient as an element of its group, in the view's user units (its own geometry,
// the map to the view as gradientTransform), stops as the input has them.
void WriteGradient(std::ostringstream& out, const GradientGeometry& g, const std::string& id) {
  auto number = [](double v) { return FormatNumber(v, 6); };
  const bool radial = g.type == GradientGeometry::Type::kRadial;
  out << "    <" << (radial ? "radialGradient" : "linearGradient") << " id=\"" << id << "\" gradientUnits=\"userSpaceOnUse\"";
  if (radial) {
    out << " cx=\"" << number(g.cx) << "\" cy=\"" << number(g.cy) << "\" r=\"" << number(g.r) << "\" fx=\""
        << number(g.fx) << "\" fy=\"" << number(g.fy) << "\"";
    if (g.fr > 0) out << " fr=\"" << number(g.fr) << "\"";
  } else {
    out << " x1=\"" << number(g.x1) << "\" y1=\"" << number(g.y1) << "\" x2=\"" << number(g.x2) << "\" y2=\""
        << number(g.y2) << "\"";
  }
  if (g.spread == GradientGeometry::Spread::kReflect) out << " spreadMethod=\"reflect\"";
  if (g.spread == GradientGeometry::Spread::kRepeat) out << " spreadMethod=\"repeat\"";
  out << " gradientTransform=\"" << MatrixText(g.to_raster) << "\">\n";
  for (const GradientGeometry::Stop& stop : g.stops) {
    out << "      <stop offset=\"" << number(stop.offset) << "\" stop-color=\"" << ToHex(stop.color) << "\"";
    if (stop.alpha < 0.999) out << " stop-opacity=\"" << FormatNumber(stop.alpha, 3) << "\"";
    out << "/>\n";
  }
  out << "    </" << (radial ? "radialGradient" : "linearGradient") << ">\n";
}

// The part's embedded image through its map to the view, clipped to the part's traced paths
// (colour-coded in the part's colour, which the clip ignores, for readers that want one).
void WriteImage(std::ostringstream& out, const PartVector& part, const Part::EmbeddedImage& image, const std::string& clip_id) {
  out << "    <clipPath id=\"" << clip_id << "\">\n";
  for (const ColorLayer& layer : part.layers) {
    out << "      <path d=\"";
    for (const Subpath& s : layer.subpaths) out << s.d;
    out << "\" fill=\"" << ToHex(layer.color) << "\" clip-rule=\"evenodd\"/>\n";
  }
  out << "    </clipPath>\n    <g clip-path=\"url(#" << clip_id << ")\"";
  if (part.opacity < 0.999) out << " opacity=\"" << FormatNumber(part.opacity, 3) << "\"";
  out << "><g transform=\"" << MatrixText(*part.image_fill) << "\">" << image.element << "</g></g>\n";
}

}  // namespace

std::string WriteViewSvg(const VectorView& view, const std::vector<Part>& parts, const SvgSize& svg_size, bool outline) {
  const PathFrame& f = view.frame;
  const int decimals = f.Decimals(6);
  const std::string side = FormatNumber(view.size * f.units_per_pixel, decimals);
  const std::string pixels = std::to_string(view.size);
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\" viewBox=\""
      << FormatNumber(f.origin_x, decimals) << " " << FormatNumber(f.origin_y, decimals) << " " << side << " " << side
      << "\" width=\"" << XmlEscape(svg_size.width.empty() ? pixels : svg_size.width) << "\" height=\""
      << XmlEscape(svg_size.height.empty() ? pixels : svg_size.height) << "\">\n";
  for (const PartVector& part : view.parts) {
    const Part& p = parts.at(part.label - 1);
    // The part's name where each editor looks: Inkscape's Objects panel (inkscape:label),
    // Illustrator's Layers panel and screen readers (<title>, data-name).
    const std::string name = XmlEscape(p.name.empty() ? p.id : p.name);
    out << "  <g id=\"" << PartElementId(p.id) << "\" data-part=\"" << XmlEscape(p.id) << "\" data-name=\"" << name
        << "\" inkscape:label=\"" << name << "\">\n    <title>" << name << "</title>\n";
    const std::string gradient_id = PartElementId(p.id) + "-fill";
    if (part.gradient_fill && !outline) WriteGradient(out, *part.gradient_fill, gradient_id);
    if (part.image_fill && p.image && !outline) {
      WriteImage(out, part, *p.image, PartElementId(p.id) + "-clip");
      out << "  </g>\n";
      continue;
    }
    for (const ColorLayer& layer : part.layers) {
      out << "    <path d=\"";
      for (const Subpath& s : layer.subpaths) out << s.d;
      if (outline) {
        out << "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"" << FormatNumber(view.size * f.units_per_pixel / 256.0, decimals) << "\"";
      } else {
        const std::string fill = part.gradient_fill ? "url(#" + gradient_id + ")" : ToHex(layer.color);
        out << "\" fill=\"" << fill << "\" fill-rule=\"evenodd\"";
        if (part.opacity < 0.999) out << " fill-opacity=\"" << FormatNumber(part.opacity, 3) << "\"";
      }
      out << "/>\n";
    }
    for (const StrokeLayer& stroke : part.strokes) {
      out << "    <path d=\"";
      for (size_t i = 0; i < stroke.subpaths.size(); ++i) out << (i ? " " : "") << stroke.subpaths[i];
      const double width = outline ? view.size * f.units_per_pixel / 256.0 : stroke.width;
      out << "\" fill=\"none\" stroke=\"" << (outline ? "#000000" : ToHex(stroke.color)) << "\" stroke-width=\""
          << FormatNumber(width, decimals) << "\" stroke-linecap=\"" << XmlEscape(stroke.linecap)
          << "\" stroke-linejoin=\"" << XmlEscape(stroke.linejoin) << "\"";
      if (!outline && stroke.opacity < 0.999) out << " stroke-opacity=\"" << FormatNumber(stroke.opacity, 3) << "\"";
      out << "/>\n";
    }
    out << "  </g>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace svg360
