// The segmentation stage's own interface between its files (not for other folders): the
// schedule, the memory reads, the hull, residual discovery, and the helpers they share.
#pragma once

#include <array>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/segment/segment.h"

namespace svg360 {

// CIELAB (OpenCV's float conversion, L 0..100) of straight-alpha RGBA composited over white.
cv::Mat LabOverWhite(const cv::Mat& rgba);

// Nearest-neighbour tour from view 0 over angular distance (SVG360 eq. 1-2).
std::vector<int> NearestNeighbourSchedule(const std::vector<ViewAngle>& views);

// The nearest-neighbour tour improved by 2-opt segment reversals and Or-opt moves of runs of up
// to three views (view 0 stays first); never longer than NearestNeighbourSchedule.
std::vector<int> SpatialSchedule(const std::vector<ViewAngle>& views);

// The k processed views nearest to `target` within `radius_deg`; if none is inside, the single
// nearest processed view. Sorted by distance (ties by index).
std::vector<int> SelectMemory(const std::vector<ViewAngle>& views, const std::vector<int>& processed, int target,
                              int k, double radius_deg);

// Votes for the labels of `target` from the memory views: every foreground pixel is
// back-projected with its depth, projected into each memory view and accepted where that
// view's depth agrees (the occlusion test) and its colour does too; accepted labels vote with weight
// exp(-angle / angle_falloff_deg), or `view_weights` (one per memory view) if given, times the
// memory pixel's trust (`memory_trust`, CV_32F per memory view, if given). Returns labels (0 = no confident label) and fills
// `confidence` (CV_32F, the winning label's share of the votes).
cv::Mat GeometricRead(const SegmentView& target, const std::vector<const SegmentView*>& memory,
                      const std::vector<const cv::Mat*>& memory_labels, const SegmentOptions& options,
                      cv::Mat* confidence = nullptr, const std::vector<float>& view_weights = {},
                      const std::vector<const cv::Mat*>& memory_trust = {});

// The key-view prior (SegmentOptions::key_projection, SVG360 §3.2 has the key frame as the one
// trusted view): every foreground pixel of `target` still labelled 0 in `labels` is
// back-projected and projected into the key view without an occlusion test. Where it lies on
// the surface view 0 shows, it takes the key label. Where it is hidden from view 0, the input's
// layer stack there decides. Its bodies (each with the decals painted on it) are met in the
// order a ray from this side meets them: a surface turned away from view 0 (the back) meets the
// first painted body first, as a drawing seen from behind; a hidden surface turned toward view 0
// meets them from the top down, past the one view 0 shows. Within a body its decals come before
// it, top down: the back of a body shows its design. The layer whose colour there (composited
// over the layers under it) is closest to the pixel's, within color_tolerance, gives the label;
// nearly equal colours go to the first met. Without layers, only the key label is tried.
// Returns the pixels it labelled.
int KeyProjectionRead(const SegmentView& target, const SegmentView& key, const cv::Mat& key_labels,
                      const std::vector<KeyLayer>& key_layers, cv::Mat& labels, const SegmentOptions& options);

// Appearance keys of one view: SLICO superpixels over its foreground, each keyed by its mean
// CIELAB colour and its centroid normalised to the silhouette's bounding box (x position_weight).
struct SuperpixelKeys {
  cv::Mat ids;                              // CV_32S, superpixel of every pixel, -1 = background
  std::vector<std::array<float, 5>> keys;   // L, a, b, weighted x, weighted y
  std::vector<int> pixels;                  // foreground pixels per superpixel
};

SuperpixelKeys ComputeSuperpixelKeys(const cv::Mat& rgba, const SegmentOptions& options);

// Each target superpixel reads the labels of its top-k nearest memory superpixels (keys by
// Euclidean distance) with softmax weights (the STCN/XMem memory read with hand-made keys),
// times the angular weight of their view; a superpixel with no memory superpixel within
// 2.5 x extend_delta_e Lab units, or without a majority, stays unlabelled.
cv::Mat AppearanceRead(const SegmentView& target, const SuperpixelKeys& target_keys,
                       const std::vector<const SegmentView*>& memory, const std::vector<const SuperpixelKeys*>& memory_keys,
                       const std::vector<const cv::Mat*>& memory_labels, const SegmentOptions& options,
                       cv::Mat* confidence = nullptr);

struct HullDepth {
  std::vector<cv::Mat> depth;  // per view, CV_32F as SegmentView::depth (+inf = background)
  double voxel_size = 0;       // object units
  int64_t voxels = 0, surface_voxels = 0;
};

// The visual hull of the views' silhouettes (alpha >= 128) on a resolution^3 voxel grid around
// the orbit centre, and its depth rendered into every view (front-most surface voxel; silhouette
// pixels it misses take the nearest hull depth). Needs only the silhouettes and the cameras.
HullDepth CarveHullDepth(const std::vector<SegmentView>& views, int resolution);

// Labels every foreground pixel of `labels` (in place). The unlabelled foreground is first split
// into colour regions (AutoSegment), then: unlabelled connected pieces smaller than
// options.small_region_share of the foreground join the neighbour with the longest border;
// larger ones extend the bordering part of the closest colour within options.extend_delta_e or
// become a new part (appended to `parts`, discovered in `view_index`).
// A small piece whose colour is far (beyond extend_delta_e) from the neighbour it joins is only
// provisional: it is marked in `provisional` (CV_8U, if given) so that it is not remembered for
// later views, where it may show large enough to be decided on its own.
// With `depth` (and `depth_step`, the largest depth difference between neighbouring pixels of
// one smooth surface, in depth units), pieces are also cut where depth jumps, and a piece's
// border counts only where depth continues across it: a newly visible back of a pot continues
// the pot, not the handle of the same colour in front of it.
void DiscoverResiduals(const cv::Mat& rgba, cv::Mat& labels, std::vector<FamilyPart>& parts, int view_index,
                       const SegmentOptions& options, cv::Mat* provisional = nullptr, const cv::Mat& depth = cv::Mat(),
                       double depth_step = 0);

// Relabels connected pieces of any label smaller than `min_pixels` to the neighbour they share
// the longest border with (removes the speckle of voting).
void RemoveSpeckles(cv::Mat& labels, int min_pixels);

}  // namespace svg360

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
