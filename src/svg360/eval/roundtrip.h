// Golden round trip of one view, as potrace's own check does: render the written SVG back with
// librsvg and compare it with the raster (and part ids) it was traced from.
#pragma once

#include <string>
#include <vector>

#include "svg360/render/view_render.h"
#include "svg360/svg/drawing.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {

struct RoundTrip {
  double min_part_iou = 1;       // over parts of at least min_part_pixels
  double weighted_part_iou = 1;  // the same, weighted by part area
  double mean_delta_e = 0;       // CIEDE2000 on the source foreground (alpha >= 0.5)
  double crack_fraction = 0;     // uncovered pixels inside the (1-px eroded) silhouette
  int parts = 0;                 // <g> parts in the SVG
  cv::Mat raster;                // the SVG rendered back
};

// `svg` is a view SVG written by WriteViewSvg for `source`.
RoundTrip CompareRoundTrip(const std::string& svg, const ViewRender& source, const std::vector<Part>& parts,
                           int min_part_pixels = 200);

// Mean CIEDE2000 between two RGBA images over the pixels where `mask` is set.
double MeanDeltaE(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask);

}  // namespace svg360
