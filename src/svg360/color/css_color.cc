#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>

#include "svg360/color/color.h"

namespace svg360 {

namespace {

struct NamedColor {
  const char* name;
  uint32_t rgb;
};
constexpr NamedColor kNamedColors[] = {
#include "css_names.inc"
};

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

uint8_t Clamp255(double v) { return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 255.0))); }

// One rgb() component: a number 0..255 or a percentage.
std::optional<double> ParseComponent(const std::string& token, double full_scale) {
  std::string t = Trim(token);
  if (t.empty()) return std::nullopt;
  const bool percent = t.back() == '%';
  if (percent) t.pop_back();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return percent ? v / 100.0 * full_scale : v;
}

}  // namespace

std::optional<CssColor> ParseCssColor(std::string_view text) {
  const std::string s = Lower(Trim(text));
  if (s.empty()) return std::nullopt;
  if (s[0] == '#') {
    const std::string hex = s.substr(1);
    std::vector<int> d;
    for (char c : hex) {
      const int v = HexDigit(c);
      if (v < 0) return std::nullopt;
      d.push_back(v);
    }
    CssColor out;
    if (d.size() == 3 || d.size() == 4) {
      out.rgb = {static_cast<uint8_t>(d[0] * 17), static_cast<uint8_t>(d[1] * 17),
                 static_cast<uint8_t>(d[2] * 17)};
      if (d.size() == 4) out.alpha = d[3] * 17 / 255.0;
      return out;
    }
    if (d.size() == 6 || d.size() == 8) {
      out.rgb = {static_cast<uint8_t>(d[0] * 16 + d[1]), static_cast<uint8_t>(d[2] * 16 + d[3]),
                 static_cast<uint8_t>(d[4] * 16 + d[5])};
      if (d.size() == 8) out.alpha = (d[6] * 16 + d[7]) / 255.0;
      return out;
    }
    return std::nullopt;
  }
  if (s.rfind("rgb", 0) == 0) {
    const size_t open = s.find('('), close = s.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close < open) return std::nullopt;
    std::string inner = s.substr(open + 1, close - open - 1);
    std::replace(inner.begin(), inner.end(), ',', ' ');
    std::replace(inner.begin(), inner.end(), '/', ' ');
    std::vector<std::string> tokens;
    size_t pos = 0;
    while (pos < inner.size()) {
      while (pos < inner.size() && inner[pos] == ' ') ++pos;
      size_t end = pos;
      while (end < inner.size() && inner[end] != ' ') ++end;
      if (end > pos) tokens.push_back(inner.substr(pos, end - pos));
      pos = end;
    }
    if (tokens.size() != 3 && tokens.size() != 4) return std::nullopt;
    CssColor out;
    double rgb[3];
    for (int i = 0; i < 3; ++i) {
      const auto v = ParseComponent(tokens[i], 255.0);
      if (!v) return std::nullopt;
      rgb[i] = *v;
    }
    out.rgb = {Clamp255(rgb[0]), Clamp255(rgb[1]), Clamp255(rgb[2])};
    if (tokens.size() == 4) {
      const auto a = ParseComponent(tokens[3], 1.0);
      if (!a) return std::nullopt;
      out.alpha = std::clamp(*a, 0.0, 1.0);
    }
    return out;
  }
  if (s == "transparent") return CssColor{{0, 0, 0}, 0.0};
  const auto* it = std::lower_bound(std::begin(kNamedColors), std::end(kNamedColors), s,
                                    [](const NamedColor& c, const std::string& key) { return key > c.name; });
  if (it != std::end(kNamedColors) && s == it->name) {
    return CssColor{{static_cast<uint8_t>(it->rgb >> 16), static_cast<uint8_t>((it->rgb >> 8) & 255),
                     static_cast<uint8_t>(it->rgb & 255)},
                    1.0};
  }
  return std::nullopt;
}

}  // namespace svg360
