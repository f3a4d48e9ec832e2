// SVG path data (the `d` attribute, SVG 1.1 §8.3) as cubic Bézier contours, for writers of
// vector formats that store only cubics (Lottie's shapes) and for the line path's view 0, which
// writes the input's own strokes.
#pragma once

#include <string_view>
#include <vector>

namespace svg360 {

struct PathPoint {
  double x = 0, y = 0;
};

// One segment from the previous end point to `end`, with the control points of a cubic. Lines
// have their controls on their end points (a Lottie vertex with zero tangents).
struct CubicSegment {
  PathPoint control1, control2, end;
};

// One subpath: its start and the segments that follow it. `closed` after Z/z: the contour runs
// back to `start` (a closing line where the last end point is elsewhere).
struct CubicContour {
  PathPoint start;
  std::vector<CubicSegment> segments;
  bool closed = false;
};

// Parses M/m, L/l, H/h, V/v, C/c, S/s, Q/q, T/t, A/a and Z/z with implicit repeats and every
// number syntax of the grammar (signs, exponents, "1.5.5", arc flags without separators).
// Quadratics become cubics exactly; arcs become cubics of at most a quarter turn each (within
// 2.7e-4 of the radius). Throws InputError naming `context` on malformed data.
std::vector<CubicContour> ParsePathData(std::string_view d, std::string_view context);

}  // namespace svg360
