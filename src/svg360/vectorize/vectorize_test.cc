#include "svg360/vectorize/vectorize.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace svg360 {
namespace {

// DilateByDisc replaces cv::dilate with the elliptical kernel in the bottom layer's overlap:
// it must give the same bytes, at every radius, near the mask's borders and for rects that
// leave the mask.
TEST(Vectorize, DiscDilationIsOpenCvsDilation) {
  std::mt19937 random(7);
  for (int trial = 0; trial < 90; ++trial) {
    const int w = 20 + int(random() % 90), h = 20 + int(random() % 90), radius = int(random() % 9);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
    for (int k = 0; k < 6; ++k) {  // blobs, lines and specks
      const cv::Point c(int(random() % w), int(random() % h));
      if (k % 3 == 0) cv::circle(mask, c, 1 + int(random() % 12), 255, -1);
      else if (k % 3 == 1) cv::line(mask, c, {int(random() % w), int(random() % h)}, 255, 1);
      else mask.at<uint8_t>(c) = 255;
    }
    if (trial >= 60) {  // noise: many short runs per row, and runs that end inside 8-byte words
      cv::Mat noise(h, w, CV_8U);
      cv::randu(noise, 0, 256);
      mask.setTo(255, noise < (trial % 3 == 0 ? 20 : 200));
    }
    const cv::Rect where(int(random() % w) - 10, int(random() % h) - 10, 5 + int(random() % w), 5 + int(random() % h));
    cv::Mat expected;
    cv::dilate(mask, expected, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1}));
    const cv::Mat got = DilateByDisc(mask, where, radius);
    ASSERT_EQ(got.size(), where.size());
    const cv::Rect inside = where & cv::Rect(0, 0, w, h);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " radius " << radius);
    EXPECT_EQ(cv::norm(got(inside - where.tl()), expected(inside), cv::NORM_INF), 0);
    EXPECT_EQ(cv::countNonZero(got) - cv::countNonZero(got(inside - where.tl())), 0);  // nothing outside the mask
    EXPECT_GT(cv::countNonZero(expected), cv::countNonZero(mask) - 1);
  }
}


// GrowUnder is the bottom layer's overlap in place: the mask ORed with its disc dilation ANDed
// with the parts in front, over a rect only; it must give the bytes the dilated copy gave, though
// it writes rows the dilation of later rows still reads.
TEST(Vectorize, GrowUnderIsTheDilationAndedWithTheBoundInPlace) {
  std::mt19937 random(11);
  int grew = 0;  // trials where the overlap added pixels: the comparison is not vacuous
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 20 + int(random() % 90), h = 20 + int(random() % 90), radius = int(random() % 9);
    cv::Mat mask(h, w, CV_8U, cv::Scalar(0)), within(h, w, CV_8U, cv::Scalar(0));
    for (int k = 0; k < 5; ++k) {
      const cv::Point c(int(random() % w), int(random() % h));
      cv::circle(mask, c, 1 + int(random() % 12), 255, -1);
      cv::circle(within, {int(random() % w), int(random() % h)}, 2 + int(random() % 20), 255, -1);
      if (k % 2) cv::line(mask, c, {int(random() % w), int(random() % h)}, 255, 1);
    }
    if (trial >= 40) {  // noise: many short runs per row
      cv::Mat noise(h, w, CV_8U);
      cv::randu(noise, 0, 256);
      mask.setTo(255, noise < 30);
    }
    const cv::Rect where(int(random() % w) - 10, int(random() % h) - 10, 5 + int(random() % w), 5 + int(random() % h));
    const cv::Rect inside = where & cv::Rect(0, 0, w, h);
    cv::Mat expected = mask.clone();
    if (!inside.empty()) expected(inside) |= DilateByDisc(mask, where, radius)(inside - where.tl()) & within(inside);
    cv::Mat got = mask.clone();
    GrowUnder(got, within, where, radius);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " radius " << radius);
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0);
    grew += cv::countNonZero(got) > cv::countNonZero(mask);
  }
  EXPECT_GT(grew, 20);
}

}  // namespace
}  // namespace svg360
