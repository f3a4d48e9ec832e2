#include "svg360/eval/novel_views.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace svg360 {
namespace {

cv::Mat Canvas() { return cv::Mat(200, 200, CV_8UC4, cv::Scalar(0, 0, 0, 0)); }

TEST(NovelViews, IdenticalViewsScoreOne) {
  cv::Mat a = Canvas();
  cv::rectangle(a, cv::Rect(50, 60, 80, 40), cv::Scalar(200, 30, 30, 255), cv::FILLED);
  const NovelViewScore s = ScoreNovelView(a, a);
  EXPECT_DOUBLE_EQ(s.iou, 1.0);
  EXPECT_DOUBLE_EQ(s.color, 1.0);
  EXPECT_EQ(s.shift, cv::Point(0, 0));
  EXPECT_DOUBLE_EQ(s.width_ratio, 1.0);
}

TEST(NovelViews, TranslationWithinTheWindowIsForgiven) {
  cv::Mat truth = Canvas(), ours = Canvas();
  cv::rectangle(truth, cv::Rect(50, 60, 80, 40), cv::Scalar(200, 30, 30, 255), cv::FILLED);
  cv::rectangle(ours, cv::Rect(75, 48, 80, 40), cv::Scalar(200, 30, 30, 255), cv::FILLED);
  const NovelViewScore s = ScoreNovelView(truth, ours);
  EXPECT_DOUBLE_EQ(s.iou, 1.0);
  EXPECT_EQ(s.shift, cv::Point(-25, 12));  // ours moved by the shift lands on the truth
  // Outside the window only part of the overlap is recovered: a 30 px offset, 10 px allowed.
  cv::Mat far = Canvas();
  cv::rectangle(far, cv::Rect(80, 60, 80, 40), cv::Scalar(200, 30, 30, 255), cv::FILLED);
  NovelViewScoreOptions narrow;
  narrow.max_shift = 10;
  const NovelViewScore n = ScoreNovelView(truth, far, narrow);
  EXPECT_EQ(n.shift, cv::Point(-10, 0));
  EXPECT_NEAR(n.iou, 60.0 / 100.0, 1e-9);  // overlap 60x40 of a 100x40 union
}

TEST(NovelViews, HalfWidthSideViewAndWrongColour) {
  // A thin relief: as tall as the truth but half as wide, and half of it the wrong colour.
  cv::Mat truth = Canvas(), ours = Canvas();
  cv::rectangle(truth, cv::Rect(40, 40, 100, 100), cv::Scalar(40, 160, 40, 255), cv::FILLED);
  cv::rectangle(ours, cv::Rect(65, 40, 50, 100), cv::Scalar(40, 160, 40, 255), cv::FILLED);
  cv::rectangle(ours, cv::Rect(65, 90, 50, 50), cv::Scalar(40, 40, 200, 255), cv::FILLED);
  const NovelViewScore s = ScoreNovelView(truth, ours);
  EXPECT_NEAR(s.iou, 0.5, 1e-9);
  EXPECT_NEAR(s.color, 0.25, 1e-9);
  EXPECT_NEAR(s.width_ratio, 0.5, 1e-9);
  EXPECT_NEAR(s.height_ratio, 1.0, 1e-9);
}

TEST(NovelViews, EmptyViewScoresZero) {
  cv::Mat truth = Canvas();
  cv::circle(truth, {100, 100}, 30, cv::Scalar(1, 2, 3, 255), cv::FILLED);
  const NovelViewScore s = ScoreNovelView(truth, Canvas());
  EXPECT_EQ(s.iou, 0);
  EXPECT_EQ(s.color, 0);
}

TEST(NovelViews, BucketsOfTheDefaultGrid) {
  EXPECT_EQ(BucketOf({45, 0}), ViewBucket::kOblique);
  EXPECT_EQ(BucketOf({315, 0}), ViewBucket::kOblique);
  EXPECT_EQ(BucketOf({90, 0}), ViewBucket::kSide);
  EXPECT_EQ(BucketOf({-90, 0}), ViewBucket::kSide);
  EXPECT_EQ(BucketOf({180, 0}), ViewBucket::kBack);
  EXPECT_EQ(BucketOf({30, 45}), ViewBucket::kPitch45);
  EXPECT_EQ(BucketOf({0, 90}), ViewBucket::kTopBottom);
  EXPECT_EQ(BucketOf({0, -90}), ViewBucket::kTopBottom);
  EXPECT_EQ(BucketOf({15, 0}), ViewBucket::kOther);
  EXPECT_EQ(BucketOf({0, -45}), ViewBucket::kOther);
}

}  // namespace
}  // namespace svg360
