// Centre lines of a stroke's mask (internal to lines/): its Zhang-Suen skeleton cut into branches
// at junctions, spurs shorter than a stroke width pruned (a sharp turn's apex kept), branches
// joined through junctions where they continue straightest, free ends extended back to where the
// stroke ended. TraceLineView draws decals and tubes with them; StrokeCentreLines (lines.h) is
// the public face.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <vector>

namespace svg360::lines_internal {

using Polyline = std::vector<cv::Point2f>;

struct TracedLine {
  Polyline points;
  bool closed = false;
  std::vector<size_t> corners;  // indices of points smoothing keeps in place (a sharp turn's apex)
  bool free_front = false, free_back = false;  // an end of the stroke, not a junction
};

// Centre lines of `mask` (see StrokeCentreLines). A mask whose skeleton is all spur is one point
// at its centroid.
std::vector<TracedLine> CentreLines(const cv::Mat& mask, double min_branch_px, double width_px);

}  // namespace svg360::lines_internal
