#include "svg360/svg/gradient.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <opencv2/imgproc.hpp>

#include "svg360/svg/renderer.h"
#include "svg360/svg/style.h"
#include "svg360/svg/transform.h"

namespace svg360 {

double GradientGeometry::Parameter(double gx, double gy) const {
  if (type == Type::kLinear) {
    const double dx = x2 - x1, dy = y2 - y1, length2 = dx * dx + dy * dy;
    return length2 > 0 ? ((gx - x1) * dx + (gy - y1) * dy) / length2 : 1.0;
  }
  // The largest t with radius fr + t (r - fr) >= 0 whose circle, centred between the focus and
  // the centre, passes through the point (cairo's radial pattern, which librsvg draws with).
  const double cdx = cx - fx, cdy = cy - fy, dr = r - fr, pdx = gx - fx, pdy = gy - fy;
  const double qa = cdx * cdx + cdy * cdy - dr * dr, qb = pdx * cdx + pdy * cdy + fr * dr,
               qc = pdx * pdx + pdy * pdy - fr * fr;
  auto radius_ok = [&](double t) { return fr + t * dr >= 0; };
  if (std::abs(qa) < 1e-12) {
    if (std::abs(qb) < 1e-12) return std::nan("");
    const double t = qc / (2 * qb);
    return radius_ok(t) ? t : std::nan("");
  }
  const double discriminant = qb * qb - qa * qc;
  if (discriminant < 0) return std::nan("");
  const double root = std::sqrt(discriminant);
  const double t1 = (qb + root) / qa, t2 = (qb - root) / qa;
  const double hi = std::max(t1, t2), lo = std::min(t1, t2);
  if (radius_ok(hi)) return hi;
  return radius_ok(lo) ? lo : std::nan("");
}

cv::Vec4d GradientGeometry::ColorAt(double t) const {
  if (stops.empty() || std::isnan(t)) return {0, 0, 0, 0};
  if (spread == Spread::kRepeat) {
    t -= std::floor(t);
  } else if (spread == Spread::kReflect) {
    t = std::fmod(std::abs(t), 2.0);
    if (t > 1) t = 2 - t;
  }
  auto color = [](const Stop& s) { return cv::Vec4d(s.color.r, s.color.g, s.color.b, 255.0 * s.alpha); };
  if (t <= stops.front().offset) return color(stops.front());
  for (size_t i = 1; i < stops.size(); ++i) {
    if (t > stops[i].offset) continue;
    const double span = stops[i].offset - stops[i - 1].offset;
    const double w = span > 0 ? (t - stops[i - 1].offset) / span : 1.0;
    return color(stops[i - 1]) * (1 - w) + color(stops[i]) * w;
  }
  return color(stops.back());
}

namespace {

// The gradient element and those its href chain reaches (attributes not set on one come from
// the next), at most 16.
std::vector<pugi::xml_node> GradientChain(const Document& doc, pugi::xml_node gradient) {
  std::vector<pugi::xml_node> chain;
  while (gradient && chain.size() < 16) {
    const std::string name = LocalName(gradient);
    if (name != "linearGradient" && name != "radialGradient") break;
    if (std::find(chain.begin(), chain.end(), gradient) != chain.end()) break;
    chain.push_back(gradient);
    gradient = doc.FindById(ReferenceId(HrefAttribute(gradient).value()));
  }
  return chain;
}

const char* ChainAttribute(const std::vector<pugi::xml_node>& chain, const char* name) {
  for (const pugi::xml_node& g : chain)
    if (pugi::xml_attribute a = g.attribute(name)) return a.value();
  return nullptr;
}

// A gradient length: a number (user units or a bounding-box fraction), "px", or a percentage of
// `reference` (the bounding box's 1, or the viewport's width, height or normalized diagonal).
std::optional<double> GradientLength(const char* text, double fallback, double reference, bool bbox) {
  if (!text) return fallback;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || !std::isfinite(v)) return std::nullopt;
  std::string unit(end);
  unit.erase(std::remove_if(unit.begin(), unit.end(), [](unsigned char ch) { return std::isspace(ch); }), unit.end());
  if (unit == "%") return bbox ? v / 100 : v / 100 * reference;
  if (unit.empty() || unit == "px") return v;
  return std::nullopt;
}

// The stops of the first gradient in the chain that has any, offsets made non-decreasing.
std::vector<GradientGeometry::Stop> ChainStops(const std::vector<pugi::xml_node>& chain) {
  std::vector<GradientGeometry::Stop> stops;
  for (const pugi::xml_node& g : chain) {
    for (pugi::xml_node s = g.first_child(); s; s = s.next_sibling()) {
      if (LocalName(s) != "stop") continue;
      const GradientStopStyle style = ResolveStop(s);
      const double offset = stops.empty() ? style.offset : std::max(style.offset, stops.back().offset);
      stops.push_back({offset, style.color, style.alpha});
    }
    if (!stops.empty()) break;
  }
  return stops;
}

// Reads the geometry attributes of the chain into `g` (gradient-space values).
bool ReadGeometryAttributes(const std::vector<pugi::xml_node>& chain, bool bbox, double view_w, double view_h,
                            GradientGeometry& g) {
  const double diagonal = std::sqrt((view_w * view_w + view_h * view_h) / 2);
  auto length = [&](const char* name, double fallback_fraction, double reference) {
    return GradientLength(ChainAttribute(chain, name), bbox ? fallback_fraction : fallback_fraction * reference,
                          reference, bbox);
  };
  if (g.type == GradientGeometry::Type::kLinear) {
    auto x1 = length("x1", 0, view_w), y1 = length("y1", 0, view_h), x2 = length("x2", 1, view_w),
         y2 = length("y2", 0, view_h);
    if (!x1 || !y1 || !x2 || !y2) return false;
    g.x1 = *x1, g.y1 = *y1, g.x2 = *x2, g.y2 = *y2;
    return true;
  }
  auto cx = length("cx", 0.5, view_w), cy = length("cy", 0.5, view_h), r = length("r", 0.5, diagonal),
       fr = length("fr", 0, diagonal);
  if (!cx || !cy || !r || !fr || *r < 0) return false;
  const char* fx_text = ChainAttribute(chain, "fx");
  const char* fy_text = ChainAttribute(chain, "fy");
  auto fx = fx_text ? GradientLength(fx_text, 0, view_w, bbox) : cx;
  auto fy = fy_text ? GradientLength(fy_text, 0, view_h, bbox) : cy;
  if (!fx || !fy) return false;
  g.cx = *cx, g.cy = *cy, g.r = *r, g.fx = *fx, g.fy = *fy, g.fr = *fr;
  return true;
}

// One coordinate of box units as a function of raster pixels, a u + b v + c, fitted to the
// element drawn with a probe gradient: a ramp from black to red along that box axis (its red
// channel is the coordinate; pixels at either end may be clamped and are left out).
std::optional<cv::Vec3d> FitBoxCoordinate(const Document& doc, const std::string& id, const CanvasTransform& canvas,
                                          const char* x2, const char* y2) {
  pugi::xml_document copy;
  if (!copy.load_string(doc.Serialize().c_str())) return std::nullopt;
  pugi::xml_node element = copy.find_node([&](const pugi::xml_node& n) { return id == n.attribute("id").value(); });
  if (!element) return std::nullopt;
  pugi::xml_node probe = copy.document_element().append_child("linearGradient");
  probe.append_attribute("id") = "svg360-box-probe";
  probe.append_attribute("x1") = "0";
  probe.append_attribute("y1") = "0";
  probe.append_attribute("x2") = x2;
  probe.append_attribute("y2") = y2;
  for (const char* color : {"#000000", "#ff0000"}) {
    pugi::xml_node stop = probe.append_child("stop");
    stop.append_attribute("offset") = color[1] == '0' ? "0" : "1";
    stop.append_attribute("stop-color") = color;
  }
  // Appended to its style, the probe fill wins over every other declaration of the element's.
  pugi::xml_attribute style = element.attribute("style");
  if (!style) style = element.append_attribute("style");
  style = (std::string(style.value()) + ";fill:url(#svg360-box-probe);fill-opacity:1").c_str();
  std::ostringstream text;
  copy.save(text, "", pugi::format_raw);
  Document probed = ParseSvg(text.str(), doc.source, LoadOptions{});
  cv::Rect roi;
  const cv::Mat rgba = SvgRenderer(probed, canvas).RenderElement(id, roi);
  if (rgba.empty()) return std::nullopt;
  cv::Mat alpha, inside;
  cv::extractChannel(rgba, alpha, 3);
  cv::erode(alpha >= 128, inside, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  cv::Matx33d normal = cv::Matx33d::zeros();
  cv::Vec3d right(0, 0, 0);
  int64_t count = 0;
  for (int y = 0; y < rgba.rows; ++y) {
    for (int x = 0; x < rgba.cols; ++x) {
      const uint8_t red = rgba.at<cv::Vec4b>(y, x)[0];
      if (!inside.at<uint8_t>(y, x) || red == 0 || red == 255) continue;
      const cv::Vec3d row(roi.x + x + 0.5, roi.y + y + 0.5, 1.0);
      normal += row * row.t();
      right += row * (red / 255.0);
      ++count;
    }
  }
  cv::Vec3d solution;
  if (count < 16 || !cv::solve(normal, right, solution, cv::DECOMP_CHOLESKY)) return std::nullopt;
  return solution;
}

// The map from objectBoundingBox units to raster pixels, as librsvg draws the element.
std::optional<Affine2> BoxToRaster(const Document& doc, const std::string& id, const CanvasTransform& canvas) {
  const std::optional<cv::Vec3d> u = FitBoxCoordinate(doc, id, canvas, "1", "0");
  const std::optional<cv::Vec3d> v = FitBoxCoordinate(doc, id, canvas, "0", "1");
  if (!u || !v) return std::nullopt;
  const Affine2 from_raster{(*u)[0], (*v)[0], (*u)[1], (*v)[1], (*u)[2], (*v)[2]};
  if (std::abs(from_raster.Determinant()) < 1e-12) return std::nullopt;
  return from_raster.Inverse();
}

}  // namespace

std::optional<GradientGeometry> ResolveGradientGeometry(const Document& doc, const pugi::xml_node& element,
                                                        const Paint& fill, const std::string& id,
                                                        const SvgRenderer& renderer, std::string& why) {
  if (LocalName(element) == "use") {
    why = "a <use>";
    return std::nullopt;
  }
  if (fill.kind != Paint::Kind::kGradient) {
    why = "not a gradient fill";
    return std::nullopt;
  }
  const std::vector<pugi::xml_node> chain = GradientChain(doc, doc.FindById(fill.gradient_id));
  if (chain.empty()) {
    why = "no gradient element";
    return std::nullopt;
  }
  GradientGeometry g;
  g.type = LocalName(chain.front()) == "radialGradient" ? GradientGeometry::Type::kRadial : GradientGeometry::Type::kLinear;
  const char* units = ChainAttribute(chain, "gradientUnits");
  const bool bbox = !units || std::string_view(units) != "userSpaceOnUse";
  if (const char* spread = ChainAttribute(chain, "spreadMethod")) {
    if (std::string_view(spread) == "reflect") g.spread = GradientGeometry::Spread::kReflect;
    if (std::string_view(spread) == "repeat") g.spread = GradientGeometry::Spread::kRepeat;
  }
  g.stops = ChainStops(chain);
  if (g.stops.empty()) {
    why = "no stops";
    return std::nullopt;
  }
  if (!ReadGeometryAttributes(chain, bbox, doc.view_width, doc.view_height, g)) {
    why = "a length svg360 does not read";
    return std::nullopt;
  }
  std::optional<Affine2> units_to_raster;
  if (bbox) {
    units_to_raster = BoxToRaster(doc, id, renderer.transform());
    if (!units_to_raster) why = "no bounding box";
  } else {
    const std::optional<Affine2> to_root = ElementToRoot(element, why);
    if (to_root) units_to_raster = CanvasAffine(renderer.transform()) * *to_root;
  }
  if (!units_to_raster) return std::nullopt;
  Affine2 gradient_transform;
  if (const char* t = ChainAttribute(chain, "gradientTransform")) {
    if (std::optional<Affine2> parsed = ParseTransformList(t)) gradient_transform = *parsed;
  }
  g.to_raster = *units_to_raster * gradient_transform;
  if (std::abs(g.to_raster.Determinant()) < 1e-12) {
    why = "a degenerate transform";
    return std::nullopt;
  }
  return g;
}

GradientMatch MatchGradient(const GradientGeometry& geometry, double opacity, const cv::Mat& rgba, const cv::Rect& roi) {
  GradientMatch match;
  if (rgba.empty()) return match;
  cv::Mat alpha, inside;
  cv::extractChannel(rgba, alpha, 3);
  cv::erode(alpha > 0, inside, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  const int64_t count = cv::countNonZero(inside);
  if (count == 0) return match;
  const int step = std::max(1, int(std::ceil(std::sqrt(double(count) / 4096.0))));
  const Affine2 from_raster = geometry.to_raster.Inverse();
  double alpha_error = 0;
  std::vector<Rgb> wanted, had;
  for (int y = 0; y < rgba.rows; y += step) {
    for (int x = 0; x < rgba.cols; x += step) {
      if (!inside.at<uint8_t>(y, x)) continue;
      const cv::Point2d g = from_raster.Apply(roi.x + x + 0.5, roi.y + y + 0.5);
      const cv::Vec4d want = geometry.ColorAt(geometry.Parameter(g.x, g.y));
      const cv::Vec4b have = rgba.at<cv::Vec4b>(y, x);
      auto byte = [](double v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); };
      alpha_error += std::abs(want[3] * opacity - have[3]);
      ++match.pixels;
      if (have[3] < 64) continue;  // a nearly clear pixel's straight colour is rounding noise
      wanted.push_back({byte(want[0]), byte(want[1]), byte(want[2])});
      had.push_back({have[0], have[1], have[2]});
    }
  }
  match.mean_delta_e = MeanDeltaE2000(wanted, had);
  match.mean_alpha_error = alpha_error / double(match.pixels);
  return match;
}

}  // namespace svg360
