// Binary-mask tracing with libpotrace (Selinger, "Potrace: a polygon-based tracing algorithm").
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace svg360 {

struct TraceOptions {
  // Speckles of at most this many pixels are dropped by potrace (its turdsize). Default 2.
  int turdsize = 2;
  // Corner threshold: smaller keeps more corners, 1.0 is potrace's default; 0 = polygons.
  double alphamax = 1.0;
  // Curve optimisation tolerance (potrace's opttolerance); 0.2 by default.
  double opttolerance = 0.2;
  // Decimals of every coordinate written (default 2).
  int precision = 2;

  void Check() const;
};

// Where traced pixel coordinates are written: out = origin + units_per_pixel * pixel. The
// identity (the default) writes pixels; the pipeline writes the input's user units (issue 17 §1).
struct PathFrame {
  double origin_x = 0, origin_y = 0;
  double units_per_pixel = 1;
  // Decimals that keep `precision` decimals of a pixel: more where a unit spans many pixels.
  int Decimals(int precision) const;
};

// One closed subpath: SVG path data ("M ... Z") and its signed pixel area (potrace's area with
// '+' for outer boundaries, '-' for holes).
struct Subpath {
  std::string d;
  double area = 0;
};

// Traces the non-zero pixels of `mask` (CV_8U). Coordinates are in the mask's pixel space
// (pixel (x, y) covers [x, x+1] x [y, y+1]) shifted by `offset`. Thread-safe.
// With `scale` != 1 the mask is a supersampled one: coordinates are divided by `scale` after
// the offset is added, and areas are in output pixels. Coordinates (not areas) are then written
// in `frame`.
std::vector<Subpath> TraceMask(const cv::Mat& mask, cv::Point2d offset, const TraceOptions& options,
                               double scale = 1.0, const PathFrame& frame = {});

// Formats a number with at most `precision` decimals and no trailing zeros ("12.5", "-3", "0.25").
std::string FormatNumber(double value, int precision);

}  // namespace svg360
