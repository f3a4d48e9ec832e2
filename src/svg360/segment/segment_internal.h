// Helpers shared by the segmentation sources (not part of the stage's interface).
#pragma once

#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/segment/segment.h"

namespace svg360::segment_internal {

// Copies into every `missing` pixel of `values` (single channel of T) the value of the nearest
// `known` pixel (both CV_8U masks; nothing happens when either is empty).
template <typename T>
void CopyFromNearest(cv::Mat& values, const cv::Mat& known, const cv::Mat& missing) {
  if (cv::countNonZero(missing) == 0 || cv::countNonZero(known) == 0) return;
  // distanceTransform's DIST_LABEL_PIXEL numbers every zero pixel of its input; each pixel gets
  // the number of the nearest one, which we map back to that pixel's value.
  cv::Mat distance, nearest;
  cv::distanceTransform(~known, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<T> value_of_index(1, T{});
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (known.at<uint8_t>(y, x)) value_of_index.push_back(values.at<T>(y, x));
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (missing.at<uint8_t>(y, x)) {
        const int index = nearest.at<int>(y, x);
        if (index > 0 && index < int(value_of_index.size())) values.at<T>(y, x) = value_of_index[index];
      }
}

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
