// Helpers shared by the segmentation sources (not part of the stage's interface).
#pragma once

#include <map>
#include <opencv2/core.hpp>

#include "svg360/color/color.h"
#include "svg360/segment/segment.h"

namespace svg360::segment_internal {

// Mean RGB of `rgba` under `mask`.
Rgb MeanColor(const cv::Mat& rgba, const cv::Mat& mask);
// For a region (CV_8U mask, within `box`): how many 4-neighbour pixel pairs it shares with each
// label outside it.
std::map<int, int> BorderCounts(const cv::Mat& labels, const cv::Mat& region, const cv::Rect& box);
// Connected pieces of equal non-zero label (8-connected), found in one pass.
struct Component {
  int label = 0;
  int area = 0;
  cv::Rect box;
};
// `ids` (CV_32S) gets the component index + 1 of every labelled pixel (0 = background).
std::vector<Component> LabelComponents(const cv::Mat& labels, cv::Mat& ids);
// Border counts of component `id` (see BorderCounts), from the `ids` map of LabelComponents.
// With `depth`, only pixel pairs whose depths differ by at most `depth_step` count.
std::map<int, int> ComponentBorder(const cv::Mat& labels, const cv::Mat& ids, int id, const cv::Rect& box,
                                   const cv::Mat& depth = cv::Mat(), double depth_step = 0);

// A full-size CV_8U mask of connected component `id` (its bounding box `box`).
cv::Mat PieceMask(const cv::Mat& components, int id, const cv::Rect& box);
// The label with the most border (ties: the lower label); 0 when there is none.
int LongestBorder(const std::map<int, int>& counts);

// Merges each discovered part into an earlier part that is the same part seen twice: colours
// within merge_delta_e and never both more than a sliver in one view, or colours within half
// of it and sharing a border wherever both are seen (one surface cut by a depth jump, as a tail
// in front of its own body). Relabels all views; returns how many parts went.
int MergeDuplicates(FamilySegmentation& family, const SegmentOptions& options);

}  // namespace svg360::segment_internal
