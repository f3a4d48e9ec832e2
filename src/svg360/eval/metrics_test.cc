#include "svg360/eval/metrics.h"

#include <gtest/gtest.h>

#include "svg360/eval/roundtrip.h"
#include "svg360/util/image.h"

namespace svg360 {
namespace {

TEST(Metrics, AdjacentViewsOfTheDefaultGridShape) {
  // A 4-view ring at pitch 0 plus one view above yaw 0.
  const auto pairs = AdjacentViews({{0, 0}, {90, 0}, {180, 0}, {270, 0}, {0, 45}});
  // Ring: 4 pairs with wrap-around; column at yaw 0: (0,0)-(0,45).
  EXPECT_EQ(pairs.size(), 5u);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(3, 0)), pairs.end());
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(0, 4)), pairs.end());
}

TEST(Metrics, MeanDeltaEIsZeroForIdenticalImagesAndPositiveOtherwise) {
  cv::Mat a(8, 8, CV_8UC4, cv::Scalar(200, 30, 30, 255)), b = a.clone();
  const cv::Mat mask = AlphaMask(a);
  EXPECT_EQ(MeanDeltaE(a, b, mask), 0.0);
  b.setTo(cv::Scalar(30, 30, 200, 255));
  EXPECT_GT(MeanDeltaE(a, b, mask), 30.0);
}

}  // namespace
}  // namespace svg360
