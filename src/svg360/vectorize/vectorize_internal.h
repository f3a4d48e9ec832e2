// The vectorizer's steps that its tests reach directly (internal to vectorize/).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/vectorize/vectorize.h"

namespace svg360::vectorize_internal {

struct Cluster {
  Lab center;
  double weight = 0;
};

// A part's colour layers: the clusters, largest first (the bottom layer covers the whole part),
// and per pixel of its box the cluster it belongs to (255 where the part is not).
struct PartColors {
  std::vector<Cluster> clusters;
  cv::Mat layer_of;  // CV_8U over the part's box
};

// A part painted with one solid colour renders with exactly that colour (flat shading), so it
// is one layer; otherwise its interior colours are clustered (antialiased edges mix colours and
// would ask for layers of their own) with as few clusters as hold 98 % of it within the ΔE.
PartColors ClusterPartColors(const ViewRender& view, const Part& part, bool gradient, const cv::Mat& visible,
                             const cv::Rect& box, int64_t count, const VectorizeOptions& options);

}  // namespace svg360::vectorize_internal
