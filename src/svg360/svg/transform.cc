#include "svg360/svg/transform.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "svg360/svg/document.h"

namespace svg360 {

Affine2 Affine2::operator*(const Affine2& n) const {
  return {a * n.a + c * n.b, b * n.a + d * n.b, a * n.c + c * n.d, b * n.c + d * n.d, a * n.e + c * n.f + e,
          b * n.e + d * n.f + f};
}

Affine2 Affine2::Inverse() const {
  const double det = Determinant();
  const double ia = d / det, ib = -b / det, ic = -c / det, id = a / det;
  return {ia, ib, ic, id, -(ia * e + ic * f), -(ib * e + id * f)};
}

Affine2 CanvasAffine(const CanvasTransform& canvas) {
  return {canvas.scale, 0, 0, canvas.scale, canvas.offset_x - canvas.scale * canvas.view_x,
          canvas.offset_y - canvas.scale * canvas.view_y};
}

namespace {

constexpr double kPi = 3.14159265358979323846;

bool IsSeparator(char ch) { return std::isspace(static_cast<unsigned char>(ch)) || ch == ','; }

// One transform function from its name and arguments, or nullopt for a wrong argument count.
std::optional<Affine2> TransformFunction(const std::string& name, const std::vector<double>& v) {
  const size_t n = v.size();
  if (name == "matrix" && n == 6) return Affine2{v[0], v[1], v[2], v[3], v[4], v[5]};
  if (name == "translate" && (n == 1 || n == 2)) return Affine2::Translate(v[0], n == 2 ? v[1] : 0);
  if (name == "scale" && (n == 1 || n == 2)) return Affine2::Scale(v[0], n == 2 ? v[1] : v[0]);
  if (name == "rotate" && (n == 1 || n == 3)) {
    const double r = v[0] * kPi / 180, cs = std::cos(r), sn = std::sin(r);
    const Affine2 rotation{cs, sn, -sn, cs, 0, 0};
    if (n == 1) return rotation;
    return Affine2::Translate(v[1], v[2]) * rotation * Affine2::Translate(-v[1], -v[2]);
  }
  if (name == "skewX" && n == 1) return Affine2{1, 0, std::tan(v[0] * kPi / 180), 1, 0, 0};
  if (name == "skewY" && n == 1) return Affine2{1, std::tan(v[0] * kPi / 180), 0, 1, 0, 0};
  return std::nullopt;
}

}  // namespace

std::optional<Affine2> ParseTransformList(std::string_view text) {
  const std::string s(text);
  Affine2 out;
  size_t i = 0;
  while (true) {
    while (i < s.size() && IsSeparator(s[i])) ++i;
    if (i == s.size()) return out;
    std::string name;
    while (i < s.size() && std::isalpha(static_cast<unsigned char>(s[i]))) name += s[i++];
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (name.empty() || i == s.size() || s[i] != '(') return std::nullopt;
    ++i;
    std::vector<double> values;
    while (true) {
      while (i < s.size() && IsSeparator(s[i])) ++i;
      if (i == s.size()) return std::nullopt;
      if (s[i] == ')') break;
      char* end = nullptr;
      const double v = std::strtod(s.c_str() + i, &end);
      if (end == s.c_str() + i || !std::isfinite(v)) return std::nullopt;
      values.push_back(v);
      i = static_cast<size_t>(end - s.c_str());
    }
    ++i;
    const std::optional<Affine2> step = TransformFunction(name, values);
    if (!step) return std::nullopt;
    out = out * *step;
  }
}

std::optional<Affine2> ElementToRoot(const pugi::xml_node& element, std::string& why) {
  std::vector<pugi::xml_node> chain;
  for (pugi::xml_node n = element; n && n.type() == pugi::node_element; n = n.parent()) chain.push_back(n);
  Affine2 out;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const std::string name = LocalName(*it);
    if (it != chain.rbegin() && (name == "svg" || name == "symbol")) {
      why = "inside a nested viewport";
      return std::nullopt;
    }
    if (pugi::xml_attribute t = it->attribute("transform")) {
      if (std::optional<Affine2> step = ParseTransformList(t.value())) out = out * *step;
    }
  }
  return out;
}

}  // namespace svg360
