#include "svg360/svg/path_data.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <string>

#include "svg360/util/error.h"

namespace svg360 {
namespace {

// Reads the numbers and command letters of path data in order.
class PathTokens {
 public:
  PathTokens(std::string_view d, std::string_view context) : d_(d), context_(context) {}

  void SkipSeparators() {
    while (pos_ < d_.size() && (std::isspace(static_cast<unsigned char>(d_[pos_])) || d_[pos_] == ',')) ++pos_;
  }
  bool AtEnd() {
    SkipSeparators();
    return pos_ >= d_.size();
  }
  // True when the next token is a number (an implicit repeat of the last command).
  bool NumberNext() {
    SkipSeparators();
    if (pos_ >= d_.size()) return false;
    const char c = d_[pos_];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }
  char Command() {
    SkipSeparators();
    const char c = d_[pos_++];
    if (!std::isalpha(static_cast<unsigned char>(c))) Fail(std::string("unexpected '") + c + "'");
    return c;
  }
  double Number() {
    if (!NumberNext()) Fail("a number is missing");
    const char* first = d_.data() + pos_;
    // from_chars takes no leading '+'.
    if (*first == '+') ++first;
    double value = 0;
    const auto [end, error] = std::from_chars(first, d_.data() + d_.size(), value);
    if (error != std::errc()) Fail("malformed number");
    pos_ = static_cast<size_t>(end - d_.data());
    return value;
  }
  // An arc's large-arc or sweep flag: one '0' or '1', which needs no separator after it ("a1 1 0
  // 104 4" is flags 1 and 0, then 4 4).
  bool Flag() {
    SkipSeparators();
    if (pos_ >= d_.size() || (d_[pos_] != '0' && d_[pos_] != '1')) Fail("an arc flag must be 0 or 1");
    return d_[pos_++] == '1';
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(std::string(context_) + ": path data: " + what + " at character " + std::to_string(pos_));
  }

 private:
  std::string_view d_, context_;
  size_t pos_ = 0;
};

PathPoint Add(PathPoint a, PathPoint b) { return {a.x + b.x, a.y + b.y}; }
PathPoint Lerp(PathPoint a, PathPoint b, double t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t}; }
PathPoint Reflect(PathPoint control, PathPoint about) { return {2 * about.x - control.x, 2 * about.y - control.y}; }

// The pen: where it is, where the subpath began, the last controls (for S and T), the contours.
struct Pen {
  std::vector<CubicContour> contours;
  PathPoint at, last_cubic_control, last_quad_control;
  char last = 0;

  CubicContour& Current(PathTokens& tokens) {
    if (contours.empty()) tokens.Fail("path data must begin with M");
    if (contours.back().closed) {  // drawing after Z starts a new subpath at the closed one's start
      const PathPoint start = contours.back().start;
      contours.push_back({start, {}, false});
    }
    return contours.back();
  }
  void Cubic(PathTokens& tokens, PathPoint c1, PathPoint c2, PathPoint end) {
    Current(tokens).segments.push_back({c1, c2, end});
    last_cubic_control = c2;
    at = end;
  }
  void Line(PathTokens& tokens, PathPoint end) { Cubic(tokens, at, end, end); }
  void Quadratic(PathTokens& tokens, PathPoint control, PathPoint end) {
    const PathPoint start = at;
    Cubic(tokens, Lerp(start, control, 2.0 / 3.0), Lerp(end, control, 2.0 / 3.0), end);
    last_quad_control = control;
  }
};

// An elliptical arc from `from` to `to` as cubics, each spanning at most a quarter turn (SVG 1.1
// implementation notes F.6.5-F.6.6: the centre parameterization, radii scaled up where they
// cannot reach; a zero radius is a line, equal ends draw nothing). A quarter-turn cubic with
// handles 4/3 tan(angle / 4) strays at most 2.7e-4 of the radius from the ellipse.
void Arc(PathTokens& tokens, Pen& pen, double rx, double ry, double rotation_degrees, bool large_arc, bool sweep, PathPoint to) {
  const PathPoint from = pen.at;
  if (from.x == to.x && from.y == to.y) return;
  rx = std::abs(rx), ry = std::abs(ry);
  if (rx == 0 || ry == 0) return pen.Line(tokens, to);
  const double phi = rotation_degrees * M_PI / 180.0, cos_phi = std::cos(phi), sin_phi = std::sin(phi);
  const double hx = (from.x - to.x) / 2, hy = (from.y - to.y) / 2;
  const double x1 = cos_phi * hx + sin_phi * hy, y1 = -sin_phi * hx + cos_phi * hy;
  const double lambda = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry);
  if (lambda > 1) rx *= std::sqrt(lambda), ry *= std::sqrt(lambda);
  const double num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
  const double den = rx * rx * y1 * y1 + ry * ry * x1 * x1;
  const double coef = (large_arc != sweep ? 1 : -1) * std::sqrt(std::max(0.0, num / den));
  const double cx1 = coef * rx * y1 / ry, cy1 = -coef * ry * x1 / rx;
  const double cx = cos_phi * cx1 - sin_phi * cy1 + (from.x + to.x) / 2;
  const double cy = sin_phi * cx1 + cos_phi * cy1 + (from.y + to.y) / 2;
  const double theta1 = std::atan2((y1 - cy1) / ry, (x1 - cx1) / rx);
  double delta = std::atan2((-y1 - cy1) / ry, (-x1 - cx1) / rx) - theta1;
  if (sweep && delta < 0) delta += 2 * M_PI;
  if (!sweep && delta > 0) delta -= 2 * M_PI;
  // On the unit circle, then onto the ellipse.
  auto onto = [&](double ux, double uy) {
    return PathPoint{cx + rx * cos_phi * ux - ry * sin_phi * uy, cy + rx * sin_phi * ux + ry * cos_phi * uy};
  };
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(delta) / (M_PI / 2) - 1e-9)));
  const double step = delta / pieces, k = 4.0 / 3.0 * std::tan(step / 4);
  for (int i = 0; i < pieces; ++i) {
    const double a = theta1 + i * step, b = a + step;
    const PathPoint c1 = onto(std::cos(a) - k * std::sin(a), std::sin(a) + k * std::cos(a));
    const PathPoint c2 = onto(std::cos(b) + k * std::sin(b), std::sin(b) - k * std::cos(b));
    pen.Cubic(tokens, c1, c2, i + 1 == pieces ? to : onto(std::cos(b), std::sin(b)));
  }
}

PathPoint ReadPoint(PathTokens& tokens, bool relative, PathPoint from) {
  PathPoint p;
  p.x = tokens.Number();
  p.y = tokens.Number();
  return relative ? Add(p, from) : p;
}

// One command's arguments (one repeat of it), drawn with the pen.
void DrawCommand(PathTokens& tokens, Pen& pen, char command) {
  const bool rel = std::islower(static_cast<unsigned char>(command));
  const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(command)));
  const char prev = static_cast<char>(std::toupper(static_cast<unsigned char>(pen.last)));
  switch (upper) {
    case 'M': {
      pen.at = ReadPoint(tokens, rel && !pen.contours.empty(), pen.at);
      pen.contours.push_back({pen.at, {}, false});
      break;
    }
    case 'L': pen.Line(tokens, ReadPoint(tokens, rel, pen.at)); break;
    case 'H': pen.Line(tokens, {tokens.Number() + (rel ? pen.at.x : 0), pen.at.y}); break;
    case 'V': pen.Line(tokens, {pen.at.x, tokens.Number() + (rel ? pen.at.y : 0)}); break;
    case 'C': {
      const PathPoint c1 = ReadPoint(tokens, rel, pen.at), c2 = ReadPoint(tokens, rel, pen.at);
      pen.Cubic(tokens, c1, c2, ReadPoint(tokens, rel, pen.at));
      break;
    }
    case 'S': {
      const PathPoint c1 = (prev == 'C' || prev == 'S') ? Reflect(pen.last_cubic_control, pen.at) : pen.at;
      const PathPoint c2 = ReadPoint(tokens, rel, pen.at);
      pen.Cubic(tokens, c1, c2, ReadPoint(tokens, rel, pen.at));
      break;
    }
    case 'Q': {
      const PathPoint control = ReadPoint(tokens, rel, pen.at);
      pen.Quadratic(tokens, control, ReadPoint(tokens, rel, pen.at));
      break;
    }
    case 'T': {
      const PathPoint control = (prev == 'Q' || prev == 'T') ? Reflect(pen.last_quad_control, pen.at) : pen.at;
      pen.Quadratic(tokens, control, ReadPoint(tokens, rel, pen.at));
      break;
    }
    case 'Z': {
      if (pen.contours.back().closed) break;  // "Z Z"
      CubicContour& contour = pen.contours.back();
      contour.closed = true;
      pen.at = contour.start;
      break;
    }
    case 'A': {
      const double rx = tokens.Number(), ry = tokens.Number(), rotation = tokens.Number();
      const bool large_arc = tokens.Flag(), sweep = tokens.Flag();
      Arc(tokens, pen, rx, ry, rotation, large_arc, sweep, ReadPoint(tokens, rel, pen.at));
      break;
    }
    default: tokens.Fail(std::string("unknown command '") + command + "'");
  }
  // After M, implicit repeats are line-tos (SVG 1.1 §8.3.2).
  pen.last = upper == 'M' ? (rel ? 'l' : 'L') : command;
}

}  // namespace

std::vector<CubicContour> ParsePathData(std::string_view d, std::string_view context) {
  PathTokens tokens(d, context);
  Pen pen;
  while (!tokens.AtEnd()) {
    const char command = tokens.Command();
    if (pen.contours.empty() && command != 'M' && command != 'm') tokens.Fail("path data must begin with M");
    DrawCommand(tokens, pen, command);
    const char repeat = pen.last;
    while ((repeat != 'Z' && repeat != 'z') && tokens.NumberNext()) DrawCommand(tokens, pen, repeat);
  }
  return pen.contours;
}

}  // namespace svg360
