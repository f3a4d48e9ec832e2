#include "svg360/vectorize/trace.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace svg360 {
namespace {

TEST(Trace, FormatsNumbersCompactly) {
  EXPECT_EQ(FormatNumber(12.5, 2), "12.5");
  EXPECT_EQ(FormatNumber(3.0, 2), "3");
  EXPECT_EQ(FormatNumber(-0.001, 2), "0");
  EXPECT_EQ(FormatNumber(0.256, 2), "0.26");
  EXPECT_EQ(FormatNumber(7.123456, 0), "7");
}

TEST(Trace, SquareWithHoleGivesOuterAndHole) {
  cv::Mat mask = cv::Mat::zeros(40, 40, CV_8U);
  mask(cv::Rect(5, 5, 30, 30)).setTo(255);
  mask(cv::Rect(15, 15, 10, 10)).setTo(0);
  TraceOptions options;
  options.alphamax = 0;  // polygons: exact corners
  const auto paths = TraceMask(mask, {100, 200}, options);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_DOUBLE_EQ(paths[0].area, 900);
  EXPECT_DOUBLE_EQ(paths[1].area, -100);
  // Corners land on pixel edges, shifted by the offset.
  EXPECT_NE(paths[0].d.find("105 205"), std::string::npos) << paths[0].d;
  EXPECT_NE(paths[0].d.find("135 235"), std::string::npos) << paths[0].d;
  EXPECT_EQ(paths[0].d.front(), 'M');
  EXPECT_EQ(paths[0].d.back(), 'Z');
}

TEST(Trace, AnyNonZeroByteIsInsideAtEveryColumn) {
  // The bitmap is packed eight bytes at a time: every non-zero value counts as inside, in every
  // column of a row wider than a word and with a ragged end (150 = 2 x 64 + 22).
  cv::Mat shape = cv::Mat::zeros(60, 150, CV_8U);
  cv::circle(shape, {70, 30}, 25, 255, -1);
  cv::rectangle(shape, {120, 5}, {149, 40}, 255, -1);  // up to the last column
  cv::rectangle(shape, {0, 45}, {9, 59}, 255, -1);     // from the first
  cv::Mat values = shape.clone();
  const uint8_t levels[] = {1, 127, 128, 255, 64, 200, 2, 129};
  for (int y = 0; y < values.rows; ++y)
    for (int x = 0; x < values.cols; ++x)
      if (values.at<uint8_t>(y, x)) values.at<uint8_t>(y, x) = levels[(x * 7 + y) % 8];
  TraceOptions options;
  options.alphamax = 0;
  const auto a = TraceMask(shape, {0, 0}, options), b = TraceMask(values, {0, 0}, options);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), a.size());
  double area = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].d, b[i].d);
    area += a[i].area;
  }
  EXPECT_DOUBLE_EQ(area, cv::countNonZero(shape));
}

TEST(Trace, EmptyMaskGivesNothingAndSpecklesAreDropped) {
  EXPECT_TRUE(TraceMask(cv::Mat::zeros(10, 10, CV_8U), {0, 0}, TraceOptions{}).empty());
  cv::Mat speck = cv::Mat::zeros(10, 10, CV_8U);
  speck.at<uint8_t>(4, 4) = 255;
  EXPECT_TRUE(TraceMask(speck, {0, 0}, TraceOptions{}).empty());
}

}  // namespace
}  // namespace svg360
