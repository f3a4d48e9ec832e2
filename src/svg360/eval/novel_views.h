// Novel views judged against real 3D ground truth (issue 16): a rendered view of ours beside the
// true view of the same camera. The orbit centre cannot be known from a drawing, so both scores
// are taken after the best integer translation of ours within a small window.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/camera/camera.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

struct NovelViewScoreOptions {
  // Largest translation tried, in pixels, either axis (default 40: the orbit centre of a 512 px
  // view is unknowable from a drawing to about that much).
  int max_shift = 40;
  // Alpha at or above which a pixel is silhouette (default 128, as the truth's renderer).
  int alpha_threshold = 128;
  // CIEDE2000 below which two foreground colours agree (default 10: same flat colour under
  // antialiasing, not a neighbouring palette entry).
  double delta_e = 10;
  void Check() const;
};

struct NovelViewScore {
  double iou = 0;     // silhouette IoU after the best translation
  double color = 0;   // share of the union of both silhouettes where both are foreground and agree
  cv::Point shift;    // translation applied to ours (pixels)
  // Width and height of our silhouette's bounding box over the truth's (0 when either is empty).
  double width_ratio = 0, height_ratio = 0;
};

// Scores `ours` against `truth` (both CV_8UC4 straight alpha, same size). Deterministic: among
// translations with the same overlap the smallest (then first in raster order) wins.
NovelViewScore ScoreNovelView(const cv::Mat& truth, const cv::Mat& ours, const NovelViewScoreOptions& options = {});

// Buckets of the default grid that the benchmark reports (views 1-50; view 0 is the input).
enum class ViewBucket { kOblique, kSide, kBack, kPitch45, kTopBottom, kOther };
// pitch 0 at yaw 45/135/225/315 -> oblique; yaw 90/270 -> side; yaw 180 -> back; pitch 45 -> the
// pitch-45 ring; pitch +-90 -> top/bottom; everything else (other pitch-0 yaws, pitch -45) other.
ViewBucket BucketOf(const ViewAngle& view);
inline constexpr EnumNames<ViewBucket, 6> kViewBucketNames{{{ViewBucket::kOblique, "yaw 45/135/225/315"}, {ViewBucket::kSide, "yaw 90/270"}, {ViewBucket::kBack, "yaw 180"}, {ViewBucket::kPitch45, "pitch-45 ring"}, {ViewBucket::kTopBottom, "top/bottom"}, {ViewBucket::kOther, "other"}}};
inline std::string ToString(ViewBucket value) { return NameOf(kViewBucketNames, value); }
const std::vector<ViewBucket>& ReportedBuckets();  // in table order, kOther left out

}  // namespace svg360
