#include "svg360/svg/path_data.h"

#include <cctype>
#include <charconv>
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
    case 'A': tokens.Fail("arcs (A/a) are not supported");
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
