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

TEST(Shape, MergedMeshKeepsTheFullGridsLooks) {
  // Issue 20's adaptive mesh: flat interior cells merge into blocks, the outline keeps the grid.
  // Against the full grid: far fewer triangles, still closed, the front view's depth within the
  // tolerance (plus the grids' own interpolation), silhouettes and part ids all but the same.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <ellipse cx="50" cy="52" rx="40" ry="30" fill="#3a7"/>
      <circle cx="35" cy="40" r="9" fill="#fd3"/>
      <path d="M70 30 L95 10 L88 45 Z" fill="#e52"/></svg>)SVG",
                             512);
  InflateOptions full, merged;
  full.shape = merged.shape = ShapePrior::kInflate;
  full.merge_tolerance_px = 0;
  merged.merge_tolerance_px = 0.25;
  Asset3D a = InflateDrawing(d, full), b = InflateDrawing(d, merged);
  FitFrame(a, FrameMode::kInput);
  FitFrame(b, FrameMode::kInput);
  EXPECT_EQ(b.mesh.CountNonManifoldEdges(), 0);
  EXPECT_LT(double(b.mesh.faces.size()), 0.5 * double(a.mesh.faces.size()));
  RenderOptions render;
  render.keep_samples = false;
  const double tolerance = 0.25 / 512;  // object units
  for (const ViewAngle view : {ViewAngle{0, 0}, ViewAngle{90, 0}, ViewAngle{45, 30}, ViewAngle{180, 0}}) {
    const ViewRender ra = RenderView(a, CameraFor(a, view), render), rb = RenderView(b, CameraFor(b, view), render);
    EXPECT_GE(MaskIou(AlphaMask(ra.rgba), AlphaMask(rb.rgba)), 0.995) << view.yaw << " " << view.pitch;
    const double same_labels = cv::countNonZero(ra.labels == rb.labels) / double(ra.labels.total());
    EXPECT_GE(same_labels, 0.998) << view.yaw << " " << view.pitch;
    if (view.yaw != 0) continue;
    // Front view: depth is the surface's z wherever both cover a pixel fully.
    cv::Mat inside;
    cv::erode(AlphaMask(ra.rgba) & AlphaMask(rb.rgba), inside, cv::Mat(), {-1, -1}, 2);
    double worst = 0;
    for (int y = 0; y < inside.rows; ++y)
      for (int x = 0; x < inside.cols; ++x)
        if (inside.at<uint8_t>(y, x))
          worst = std::max(worst, std::abs(double(ra.depth.at<float>(y, x)) - rb.depth.at<float>(y, x)));
    EXPECT_LE(worst, 2 * tolerance);
  }
}

}  // namespace
}  // namespace svg360
