#include "svg360/util/image.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svg360/util/testing.h"

namespace svg360 {
namespace {

TEST(Image, PngRoundTripKeepsStraightAlpha) {
  cv::Mat rgba(4, 5, CV_8UC4, cv::Scalar(10, 200, 30, 77));
  rgba.at<cv::Vec4b>(1, 2) = {255, 0, 0, 255};
  const auto path = testing::TempDir("png") / "a.png";
  WritePng(path, rgba);
  cv::Mat back = ReadPngRgba(path);
  ASSERT_EQ(back.size(), rgba.size());
  EXPECT_EQ(cv::norm(back, rgba, cv::NORM_INF), 0.0);
  EXPECT_EQ(back.at<cv::Vec4b>(1, 2), cv::Vec4b(255, 0, 0, 255));
}

// Every kind of image WritePng takes comes back exactly from another decoder (OpenCV's, which
// gives B,G,R order), from a sub-rectangle (row stride != width) too, and the same pixels give
// the same bytes.
TEST(Image, EncodePngRoundTripsEveryKindAndIsDeterministic) {
  cv::RNG rng(7);
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    cv::Mat big(37, 53, type);
    rng.fill(big, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 65536 : 256);
    const cv::Mat image = big(cv::Rect(3, 2, 41, 30));  // not continuous
    const std::vector<uint8_t> bytes = EncodePng(image);
    EXPECT_EQ(bytes, EncodePng(image.clone()));
    cv::Mat back = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), type);
    if (type == CV_8UC3) cv::cvtColor(back, back, cv::COLOR_BGR2RGB);
    if (type == CV_8UC4) cv::cvtColor(back, back, cv::COLOR_BGRA2RGBA);
    EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0) << "type " << type;
  }
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32F, cv::Scalar(0))), std::logic_error);
  EXPECT_THROW(WritePng("/nonexistent-dir/a.png", cv::Mat(4, 4, CV_8UC4, cv::Scalar::all(0))), std::runtime_error);
}

// ShrinkByArea is an area average: within one level of cv::resize's INTER_AREA at a ratio that
// splits pixels (590 -> 160), exact at whole ratios, flat images stay flat.
TEST(Image, ShrinkByAreaAveragesTheAreaEachPixelCovers) {
  cv::Mat noise(590, 590, CV_8UC4);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat reference;
  cv::resize(noise, reference, {160, 160}, 0, 0, cv::INTER_AREA);
  const cv::Mat shrunk = ShrinkByArea(noise, {160, 160});
  ASSERT_EQ(shrunk.type(), CV_8UC4);
  EXPECT_LE(cv::norm(shrunk, reference, cv::NORM_INF), 1);
  cv::Mat steps(8, 8, CV_8UC1);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) steps.at<uint8_t>(y, x) = uint8_t(x < 4 ? 10 * y : 200);
  const cv::Mat half = ShrinkByArea(steps, {4, 4});
  EXPECT_EQ(half.at<uint8_t>(0, 0), 5);    // (0 + 0 + 10 + 10) / 4, rounded half up
  EXPECT_EQ(half.at<uint8_t>(3, 1), 65);   // rows 6 and 7: 60 and 70
  EXPECT_EQ(half.at<uint8_t>(2, 3), 200);  // a flat area stays flat
  const cv::Mat flat(333, 517, CV_8UC3, cv::Scalar(17, 128, 255));
  EXPECT_EQ(cv::norm(ShrinkByArea(flat, {97, 64}), cv::Mat(64, 97, CV_8UC3, cv::Scalar(17, 128, 255)), cv::NORM_INF), 0);
}

TEST(Image, MaskIou) {
  cv::Mat a = cv::Mat::zeros(10, 10, CV_8U), b = cv::Mat::zeros(10, 10, CV_8U);
  a(cv::Rect(0, 0, 4, 10)).setTo(255);  // 40 px
  b(cv::Rect(2, 0, 4, 10)).setTo(255);  // 40 px, 20 shared
  EXPECT_NEAR(MaskIou(a, b), 20.0 / 60.0, 1e-12);
  EXPECT_EQ(MaskIou(cv::Mat::zeros(3, 3, CV_8U), cv::Mat::zeros(3, 3, CV_8U)), 1.0);
}

TEST(Image, LabelColorsAreStableAndDistinct) {
  EXPECT_EQ(LabelColor(0), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(LabelColor(7), LabelColor(7));
  EXPECT_NE(LabelColor(1), LabelColor(2));
}

}  // namespace
}  // namespace svg360

namespace svg360 {
namespace {
TEST(Image, SsimIsOneForEqualImagesAndLowerForNoise) {
  cv::Mat a(64, 64, CV_8UC4, cv::Scalar(200, 100, 50, 255));
  cv::circle(a, {32, 32}, 15, cv::Scalar(10, 20, 30, 255), -1);
  EXPECT_NEAR(Ssim(a, a), 1.0, 1e-12);
  cv::Mat b = a.clone();
  cv::Mat noise(64, 64, CV_8UC4);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar(60, 60, 60, 0));
  b += noise;
  EXPECT_LT(Ssim(a, b), 0.9);
}
}  // namespace
}  // namespace svg360

namespace svg360 {
namespace {
TEST(Image, NearestSourcePixelIsTheClosestSourceOrItself) {
  cv::Mat sources(20, 30, CV_8U, cv::Scalar(0));
  EXPECT_EQ(NearestSourcePixel(sources).at<cv::Vec2i>(5, 5), cv::Vec2i(-1, -1));
  sources.at<uint8_t>(2, 3) = 255;   // (x 3, y 2)
  sources.at<uint8_t>(15, 25) = 255;  // (x 25, y 15)
  const cv::Mat nearest = NearestSourcePixel(sources);
  EXPECT_EQ(nearest.at<cv::Vec2i>(2, 3), cv::Vec2i(3, 2));
  EXPECT_EQ(nearest.at<cv::Vec2i>(0, 0), cv::Vec2i(3, 2));
  EXPECT_EQ(nearest.at<cv::Vec2i>(19, 29), cv::Vec2i(25, 15));
  EXPECT_EQ(nearest.at<cv::Vec2i>(14, 20), cv::Vec2i(25, 15));
  EXPECT_EQ(nearest.at<cv::Vec2i>(6, 8), cv::Vec2i(3, 2));
}
}  // namespace
}  // namespace svg360
