#include "svg360/svg/style.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>

namespace svg360 {

namespace {

std::string Trim(std::string s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// The declarations of a style attribute ("fill: red; stroke: none"): lower-case property names,
// trimmed values, "!important" dropped; a later declaration of a property wins.
std::map<std::string, std::string> StyleAttribute(const pugi::xml_node& node) {
  const std::string style = node.attribute("style").value();
  std::map<std::string, std::string> out;
  size_t pos = 0;
  while (pos < style.size()) {
    size_t end = style.find(';', pos);
    if (end == std::string::npos) end = style.size();
    const std::string decl = style.substr(pos, end - pos);
    const size_t colon = decl.find(':');
    if (colon != std::string::npos) {
      std::string key = Trim(decl.substr(0, colon));
      std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
      std::string value = Trim(decl.substr(colon + 1));
      if (const size_t bang = value.find("!important"); bang != std::string::npos) value = Trim(value.substr(0, bang));
      out[key] = value;
    }
    pos = end + 1;
  }
  return out;
}

// Declarations of one element: presentation attributes, overridden by the style attribute.
std::map<std::string, std::string> Declarations(const pugi::xml_node& node) {
  static const char* kProperties[] = {"fill",         "stroke", "fill-opacity", "stroke-opacity",
                                      "stroke-width", "opacity", "fill-rule",   "color",
                                      "stop-color",   "stop-opacity", "stroke-linecap", "stroke-linejoin"};
  std::map<std::string, std::string> out;
  for (const char* p : kProperties) {
    if (pugi::xml_attribute a = node.attribute(p)) out[p] = Trim(a.value());
  }
  for (auto& [key, value] : StyleAttribute(node)) out[key] = std::move(value);
  return out;
}

std::optional<double> ParseNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !std::isfinite(v)) return std::nullopt;
  if (*end == '%') v /= 100.0;
  return v;
}

void CollectStops(const Document& doc, pugi::xml_node gradient, Paint& paint) {
  // Stops come from the gradient or, when it has none, from the gradient it references.
  for (int hops = 0; gradient && hops < 16; ++hops) {
    bool any = false;
    for (pugi::xml_node stop = gradient.first_child(); stop; stop = stop.next_sibling()) {
      if (LocalName(stop) != "stop") continue;
      any = true;
      const GradientStopStyle style = ResolveStop(stop);
      paint.stops.push_back(style.color);
      paint.stop_alpha.push_back(style.alpha);
    }
    if (any) return;
    gradient = doc.FindById(ReferenceId(HrefAttribute(gradient).value()));
  }
}

Paint ParsePaint(const Document& doc, const std::string& value, const ComputedStyle& current,
                 const Paint& inherited) {
  Paint paint;
  if (value == "inherit") return inherited;
  if (value == "none") return paint;
  if (value == "currentColor" || value == "currentcolor") {
    paint.kind = Paint::Kind::kColor;
    paint.color = current.color;
    return paint;
  }
  if (value.rfind("url(", 0) == 0) {
    const std::string id = ReferenceId(value);
    pugi::xml_node target = doc.FindById(id);
    const std::string name = target ? LocalName(target) : "";
    if (name == "linearGradient" || name == "radialGradient") {
      paint.kind = Paint::Kind::kGradient;
      paint.gradient_id = id;
      CollectStops(doc, target, paint);
      if (paint.stops.empty()) paint.kind = Paint::Kind::kNone;  // a gradient without stops paints nothing
      return paint;
    }
    // A pattern or a missing reference: use the fallback colour after the url() if any.
    const size_t close = value.find(')');
    const std::string fallback = close == std::string::npos ? "" : Trim(value.substr(close + 1));
    if (auto c = ParseCssColor(fallback)) {
      paint.kind = Paint::Kind::kColor;
      paint.color = c->rgb;
      paint.alpha = c->alpha;
      return paint;
    }
    paint.kind = target ? Paint::Kind::kUnresolved : Paint::Kind::kNone;
    return paint;
  }
  if (auto c = ParseCssColor(value)) {
    paint.kind = Paint::Kind::kColor;
    paint.color = c->rgb;
    paint.alpha = c->alpha;
    return paint;
  }
  paint.kind = Paint::Kind::kUnresolved;
  return paint;
}

// Applies one element's declarations on top of the inherited style.
ComputedStyle Apply(const Document& doc, const pugi::xml_node& node, const ComputedStyle& parent) {
  ComputedStyle style = parent;  // inherited properties carry over
  const auto decl = Declarations(node);
  auto get = [&](const char* key) -> const std::string* {
    auto it = decl.find(key);
    return it == decl.end() ? nullptr : &it->second;
  };
  if (auto v = get("color")) {
    if (*v != "inherit")
      if (auto c = ParseCssColor(*v)) style.color = c->rgb;
  }
  if (auto v = get("fill")) style.fill = ParsePaint(doc, *v, style, parent.fill);
  if (auto v = get("stroke")) style.stroke = ParsePaint(doc, *v, style, parent.stroke);
  if (auto v = get("fill-opacity"); v && *v != "inherit") {
    if (auto n = ParseNumber(*v)) style.fill_opacity = std::clamp(*n, 0.0, 1.0);
  }
  if (auto v = get("stroke-opacity"); v && *v != "inherit") {
    if (auto n = ParseNumber(*v)) style.stroke_opacity = std::clamp(*n, 0.0, 1.0);
  }
  if (auto v = get("stroke-width"); v && *v != "inherit") {
    if (auto n = ParseNumber(*v)) style.stroke_width = std::max(0.0, *n);
  }
  if (auto v = get("fill-rule"); v && (*v == "evenodd" || *v == "nonzero")) style.fill_rule = *v;
  if (auto v = get("stroke-linecap"); v && (*v == "butt" || *v == "round" || *v == "square")) style.stroke_linecap = *v;
  if (auto v = get("stroke-linejoin");
      v && (*v == "miter" || *v == "round" || *v == "bevel" || *v == "arcs" || *v == "miter-clip")) {
    style.stroke_linejoin = *v;
  }
  if (auto v = get("opacity")) {
    if (auto n = ParseNumber(*v)) style.opacity = parent.opacity * std::clamp(*n, 0.0, 1.0);
  }
  return style;
}

ComputedStyle InitialStyle() {
  ComputedStyle style;
  style.fill.kind = Paint::Kind::kColor;  // SVG's initial fill is black
  style.fill.color = {0, 0, 0};
  return style;
}

}  // namespace

GradientStopStyle ResolveStop(const pugi::xml_node& stop) {
  GradientStopStyle out;
  const auto decl = Declarations(stop);
  if (auto it = decl.find("stop-color"); it != decl.end()) {
    if (auto c = ParseCssColor(it->second)) {
      out.color = c->rgb;
      out.alpha = c->alpha;
    }
  }
  if (auto it = decl.find("stop-opacity"); it != decl.end()) {
    if (auto v = ParseNumber(it->second)) out.alpha *= std::clamp(*v, 0.0, 1.0);
  }
  if (auto v = ParseNumber(Trim(stop.attribute("offset").value()))) out.offset = std::clamp(*v, 0.0, 1.0);
  return out;
}

std::string DeclaredProperty(const pugi::xml_node& node, std::string_view property) {
  const std::map<std::string, std::string> style = StyleAttribute(node);
  if (auto it = style.find(std::string(property)); it != style.end() && !it->second.empty()) return it->second;
  return Trim(node.attribute(std::string(property).c_str()).value());
}

ComputedStyle ResolveStyle(const Document& doc, const pugi::xml_node& node) {
  std::vector<pugi::xml_node> chain;
  for (pugi::xml_node n = node; n && n.type() == pugi::node_element; n = n.parent()) chain.push_back(n);
  ComputedStyle style = InitialStyle();
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) style = Apply(doc, *it, style);
  // <use>: the referenced content inherits from the <use>; follow use chains a few levels.
  pugi::xml_node current = node;
  for (int hops = 0; hops < 8 && LocalName(current) == "use"; ++hops) {
    pugi::xml_node target = doc.FindById(ReferenceId(HrefAttribute(current).value()));
    if (!target) break;
    style = Apply(doc, target, style);
    // A referenced group or symbol paints with its first drawable descendant's fill.
    pugi::xml_node leaf = target;
    while (leaf && leaf.first_child() && leaf.first_child().type() == pugi::node_element &&
           (LocalName(leaf) == "g" || LocalName(leaf) == "symbol" || LocalName(leaf) == "svg")) {
      leaf = leaf.first_child();
      style = Apply(doc, leaf, style);
    }
    current = leaf;
  }
  return style;
}

}  // namespace svg360
