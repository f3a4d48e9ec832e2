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

TEST(Trace, EmptyMaskGivesNothingAndSpecklesAreDropped) {
  EXPECT_TRUE(TraceMask(cv::Mat::zeros(10, 10, CV_8U), {0, 0}, TraceOptions{}).empty());
  cv::Mat speck = cv::Mat::zeros(10, 10, CV_8U);
  speck.at<uint8_t>(4, 4) = 255;
  EXPECT_TRUE(TraceMask(speck, {0, 0}, TraceOptions{}).empty());
}

}  // namespace
}  // namespace svg360
