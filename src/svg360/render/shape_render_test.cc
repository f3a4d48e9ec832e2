#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "svg360/lift/inflate/inflate.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/image.h"

// Shape priors seen through the renderer (issue 10): silhouettes of revolved and extruded bodies.
namespace svg360 {
namespace {

Drawing FromText(const std::string& text, int size = 256) {
  InputOptions options;
  options.size = size;
  return BuildDrawing(ParseSvg(text, "test.svg", options.load), options);
}

cv::Mat Silhouette(const Asset3D& asset, double yaw) {
  RenderOptions render;
  render.keep_samples = false;
  return AlphaMask(RenderView(asset, CameraFor(asset, {yaw, 0}), render).rgba);
}

// A cup drawn frontally: a tapered body, a rim band and a foot, all symmetric about x = 50.
const char* kCup = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
  <path d="M25 20 L75 20 L68 85 L32 85 Z" fill="#c0392b"/>
  <rect x="23" y="16" width="54" height="8" fill="#f1c40f"/>
  <rect x="30" y="84" width="40" height="6" fill="#7f8c8d"/></svg>)SVG";

TEST(Shape, RevolvedCupLooksTheSameFromTheSide) {
  const Drawing d = FromText(kCup, 256);
  InflateOptions options;
  options.shape = ShapePrior::kRevolve;
  LiftReport report;
  Asset3D asset = InflateDrawing(d, options, &report);
  FitFrame(asset, FrameMode::kInput);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  const cv::Mat front = Silhouette(asset, 0);
  for (double yaw : {45.0, 90.0, 135.0, 180.0}) {
    const double iou = MaskIou(front, Silhouette(asset, yaw));
    EXPECT_GE(iou, 0.97) << "yaw " << yaw;
  }
  // The front view still reproduces the input's silhouette.
  cv::Mat input_alpha = AlphaMask(d.raster);
  EXPECT_GE(MaskIou(front, input_alpha), 0.99);
}

TEST(Shape, InflatedCupIsAThinLensFromTheSide) {
  // What revolve is for: with inflation the cup is much narrower at yaw 90.
  const Drawing d = FromText(kCup, 256);
  InflateOptions options;
  options.shape = ShapePrior::kInflate;
  Asset3D asset = InflateDrawing(d, options);
  FitFrame(asset, FrameMode::kInput);
  EXPECT_LT(MaskIou(Silhouette(asset, 0), Silhouette(asset, 90)), 0.9);
}

TEST(Shape, ExtrudedSquareIsASlabOfTheChosenThickness) {
  const int size = 256;
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="20" y="20" width="60" height="60" fill="#2e86de"/></svg>)SVG",
                             size);
  InflateOptions options;
  options.shape = ShapePrior::kExtrude;
  options.box_depth = 0.25;  // of the smaller side (a square: either): 0.25 * 60 % * 256 px = 38.4 px
  options.box_bevel = 0;
  Asset3D asset = InflateDrawing(d, options);
  FitFrame(asset, FrameMode::kInput);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  const cv::Mat side = Silhouette(asset, 90);
  const cv::Rect box = cv::boundingRect(side);
  const double expected_width = 0.25 * 0.6 * size;
  EXPECT_NEAR(box.width, expected_width, 1.0 + 0.5);  // pixel rounding of both edges
  EXPECT_NEAR(box.height, 0.6 * size, 1.5);
  // A rectangle: every row of the middle 90 % is (nearly) as wide as the slab.
  int narrow_rows = 0;
  for (int y = box.y + box.height / 20; y < box.y + box.height - box.height / 20; ++y)
    narrow_rows += cv::countNonZero(side.row(y)) < expected_width - 1.5;
  EXPECT_EQ(narrow_rows, 0);
  // Seen from the front it is the input square.
  EXPECT_GE(MaskIou(Silhouette(asset, 0), AlphaMask(d.raster)), 0.99);
}

}  // namespace
}  // namespace svg360
