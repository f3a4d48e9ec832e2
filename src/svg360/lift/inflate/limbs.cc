// Thin limbs hanging from a profile (legs, stalks) and their far-side twins.
#include "svg360/lift/inflate/lift_internal.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360::lift_internal {

std::vector<Limb> FindLimbs(const std::vector<int>& owner, const BodyGrid& grid, const std::vector<float>& half,
                            const LiftFrame& frame) {
  const int n = frame.n;
  cv::Mat mask(n, n, CV_8U);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) mask.at<uint8_t>(j, i) = owner[size_t(j) * n + i] ? 255 : 0;
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double radius = 0;
  cv::minMaxLoc(distance, nullptr, &radius);
  const int open_r = std::max(2, int(std::lround(0.3 * radius)));
  cv::Mat body, thin, labels, stats, centroids;
  cv::morphologyEx(mask, body, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * open_r + 1, 2 * open_r + 1}));
  const cv::Rect box = cv::boundingRect(mask);
  int body_bottom = -1;
  for (int j = 0; j < n; ++j)
    if (cv::countNonZero(body.row(j))) body_bottom = j;
  thin = mask & ~body;
  const int count = cv::connectedComponentsWithStats(thin, labels, stats, centroids, 8, CV_32S);
  cv::Mat near_body;
  cv::dilate(body, near_body, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  std::vector<Limb> limbs;
  for (int c = 1; c < count; ++c) {
    const int h = stats.at<int>(c, cv::CC_STAT_HEIGHT), area = stats.at<int>(c, cv::CC_STAT_AREA);
    const int top = stats.at<int>(c, cv::CC_STAT_TOP), left = stats.at<int>(c, cv::CC_STAT_LEFT);
    const int right = left + stats.at<int>(c, cv::CC_STAT_WIDTH);
    if (h < 0.12 * box.height || h < 2.0 * double(area) / h) continue;  // short or not elongated
    // Where it touches the body: at its top (a leg) or its bottom (an ear), not along its side;
    // the body's cross-section there is its deepest point in the contact columns.
    double contact_y = 0, contact_half = 0;
    int contacts = 0;
    std::set<int> columns;
    for (int j = top; j < top + h; ++j)
      for (int i = left; i < right; ++i)
        if (labels.at<int>(j, i) == c && near_body.at<uint8_t>(j, i)) {
          ++contacts;
          contact_y += j;
          columns.insert(i);
        }
    for (int i : columns)
      for (int j = 0; j < n; ++j)
        if (body.at<uint8_t>(j, i)) contact_half = std::max(contact_half, double(half[grid.unknown[grid.Index(i, j)]]));
    if (contacts == 0) continue;  // a separate piece, not a limb
    const double where = (contact_y / contacts - top) / std::max(1, h - 1);
    // Only limbs hanging from their top (legs): an upward one (an ear, an antler, a guitar's
    // neck) stays on the mid-plane, neither twinned nor a stalk (docs/corpus.md).
    if (where > 0.25) continue;
    Limb limb;
    limb.owner.assign(size_t(n) * n, 0);
    for (int j = top; j < top + h; ++j)
      for (int i = left; i < right; ++i)
        if (labels.at<int>(j, i) == c) limb.owner[size_t(j) * n + i] = owner[size_t(j) * n + i];
    limb.offset = float(0.6 * contact_half);
    limb.stands = where <= 0.25 && top + h >= box.y + box.height - std::max(2.0, 0.05 * box.height);
    limb.carries = limb.stands && body_bottom < top + h / 2;
    limbs.push_back(std::move(limb));
  }
  return limbs;
}

const Limb* FindStalk(const std::vector<Limb>& limbs) {
  if (std::count_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }) != 1) return nullptr;
  const auto it = std::find_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; });
  return it->carries ? &*it : nullptr;
}

std::vector<Limb> TwinnedLimbs(std::vector<Limb> limbs) {
  if (std::count_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }) < 2)
    limbs.erase(std::remove_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }), limbs.end());
  return limbs;
}

}  // namespace svg360::lift_internal
