#include "svg360/eval/novel_views.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "svg360/color/color.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

namespace svg360 {

namespace {

uint32_t PackRgb(const cv::Vec4b& p) { return uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]; }

// Overlap of `ours` moved by every (dx, dy) in [-s, s]^2 with `truth`, as counts: the correlation
// of the two masks, with the truth padded so that nothing of ours leaves the frame.
cv::Mat OverlapPerShift(const cv::Mat& truth_mask, const cv::Mat& ours_mask, int s) {
  cv::Mat truth_f, ours_f, padded, overlap;
  truth_mask.convertTo(truth_f, CV_32F, 1.0 / 255);
  ours_mask.convertTo(ours_f, CV_32F, 1.0 / 255);
  cv::copyMakeBorder(truth_f, padded, s, s, s, s, cv::BORDER_CONSTANT, 0);
  // result(y, x) = sum ours(p) truth(p + (x - s, y - s)): ours moved by (x - s, y - s).
  cv::matchTemplate(padded, ours_f, overlap, cv::TM_CCORR);
  return overlap;
}

}  // namespace

void NovelViewScoreOptions::Check() const {
  CheckOption(max_shift >= 0 && max_shift <= 1000, "--max-shift", "must be 0 to 1000 pixels");
  CheckOption(alpha_threshold >= 1 && alpha_threshold <= 255, "--alpha-threshold", "must be 1 to 255");
  CheckOption(delta_e > 0, "--delta-e", "must be positive");
}

NovelViewScore ScoreNovelView(const cv::Mat& truth, const cv::Mat& ours, const NovelViewScoreOptions& options) {
  options.Check();
  CheckInvariant(truth.type() == CV_8UC4 && ours.type() == CV_8UC4 && truth.size() == ours.size(),
                 "ScoreNovelView: two RGBA images of one size expected");
  const cv::Mat truth_mask = AlphaMask(truth, options.alpha_threshold);
  const cv::Mat ours_mask = AlphaMask(ours, options.alpha_threshold);
  const double truth_area = cv::countNonZero(truth_mask), ours_area = cv::countNonZero(ours_mask);
  NovelViewScore score;
  if (truth_area == 0 || ours_area == 0) return score;
  const cv::Rect tb = cv::boundingRect(truth_mask), ob = cv::boundingRect(ours_mask);
  score.width_ratio = double(ob.width) / tb.width;
  score.height_ratio = double(ob.height) / tb.height;

  // Step 1: the translation of largest overlap (smallest shift on ties, so the result does not
  // depend on floating-point noise in the correlation).
  const int s = options.max_shift;
  const cv::Mat overlap = OverlapPerShift(truth_mask, ours_mask, s);
  long best = -1;
  int best_r2 = 0;
  for (int y = 0; y < overlap.rows; ++y) {
    for (int x = 0; x < overlap.cols; ++x) {
      const long count = std::lround(overlap.at<float>(y, x));
      const int dx = x - s, dy = y - s, r2 = dx * dx + dy * dy;
      if (count > best || (count == best && r2 < best_r2)) {
        best = count;
        best_r2 = r2;
        score.shift = {dx, dy};
      }
    }
  }

  // Step 2: IoU and colour agreement with ours moved by that shift, counted exactly. Colours go
  // through lcms2 once per distinct colour, CIEDE2000 once per distinct pair.
  const int dx = score.shift.x, dy = score.shift.y;
  std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (truth, ours) colour where both are foreground
  for (int y = std::max(0, dy); y < std::min(truth.rows, ours.rows + dy); ++y)
    for (int x = std::max(0, dx); x < std::min(truth.cols, ours.cols + dx); ++x)
      if (truth_mask.at<uint8_t>(y, x) && ours_mask.at<uint8_t>(y - dy, x - dx))
        pairs.emplace_back(PackRgb(truth.at<cv::Vec4b>(y, x)), PackRgb(ours.at<cv::Vec4b>(y - dy, x - dx)));
  std::unordered_map<uint32_t, Lab> lab;
  std::vector<uint32_t> keys;
  for (const auto& [a, b] : pairs)
    for (uint32_t c : {a, b})
      if (lab.emplace(c, Lab{}).second) keys.push_back(c);
  std::vector<Rgb> to_convert;
  for (uint32_t c : keys) to_convert.push_back({uint8_t(c >> 16), uint8_t(c >> 8), uint8_t(c)});
  const std::vector<Lab> converted = ToLab(to_convert);
  for (size_t i = 0; i < keys.size(); ++i) lab[keys[i]] = converted[i];
  std::unordered_map<uint64_t, bool> agrees;
  long agreeing = 0;
  for (const auto& [a, b] : pairs) {
    auto it = agrees.find(uint64_t(a) << 24 | b);
    if (it == agrees.end()) it = agrees.emplace(uint64_t(a) << 24 | b, DeltaE2000(lab[a], lab[b]) < options.delta_e).first;
    agreeing += it->second;
  }
  const long both = static_cast<long>(pairs.size());
  const double union_area = truth_area + ours_area - double(both);
  score.iou = both / union_area;
  score.color = agreeing / union_area;
  return score;
}

ViewBucket BucketOf(const ViewAngle& view) {
  const double pitch = view.pitch;
  double yaw = std::fmod(view.yaw, 360.0);
  if (yaw < 0) yaw += 360;
  auto near = [](double a, double b) { return std::abs(a - b) < 1e-6; };
  if (near(std::abs(pitch), 90)) return ViewBucket::kTopBottom;
  if (near(pitch, 45)) return ViewBucket::kPitch45;
  if (near(pitch, 0)) {
    if (near(yaw, 90) || near(yaw, 270)) return ViewBucket::kSide;
    if (near(yaw, 180)) return ViewBucket::kBack;
    if (near(yaw, 45) || near(yaw, 135) || near(yaw, 225) || near(yaw, 315)) return ViewBucket::kOblique;
  }
  return ViewBucket::kOther;
}

const std::vector<ViewBucket>& ReportedBuckets() {
  static const std::vector<ViewBucket> buckets = {ViewBucket::kOblique, ViewBucket::kSide, ViewBucket::kBack,
                                                  ViewBucket::kPitch45, ViewBucket::kTopBottom};
  return buckets;
}

}  // namespace svg360
