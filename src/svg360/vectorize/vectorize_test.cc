#include "svg360/vectorize/vectorize.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <limits>
#include <random>

#include "svg360/svg/renderer.h"
#include "svg360/vectorize/vectorize_internal.h"
#include "svg360/vectorize/view_svg.h"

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


// A hand-made view: `size` pixels, nothing drawn yet (depth +inf, labels 0, transparent).
ViewRender BlankView(int size) {
  ViewRender v;
  v.rgba = cv::Mat(size, size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  v.labels = cv::Mat(size, size, CV_16U, cv::Scalar(0));
  v.depth = cv::Mat(size, size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  return v;
}

// Paints part `label` over `rect` at `depth` with `rgba`.
void PaintPart(ViewRender& v, const cv::Rect& rect, int label, float depth, const cv::Vec4b& rgba) {
  v.rgba(rect).setTo(cv::Scalar(rgba[0], rgba[1], rgba[2], rgba[3]));
  v.labels(rect).setTo(label);
  v.depth(rect).setTo(depth);
}

Part SolidPart(int label, Rgb color) {
  Part p;
  p.label = label;
  p.id = "p" + std::to_string(label);
  p.paint_order = label - 1;
  p.fill.kind = Paint::Kind::kColor;
  p.fill.color = color;
  p.color = color;
  return p;
}

// PartOrder (SVG360 §3.3's back-to-front stacking): depth decides across a boundary, paint order
// where the depths agree (a decal on its body).
TEST(Vectorize, PartOrderStacksByDepthThenPaintOrder) {
  ViewRender v = BlankView(40);
  PaintPart(v, {0, 0, 40, 40}, 1, 5.f, {200, 0, 0, 255});   // the body, behind
  PaintPart(v, {10, 10, 10, 10}, 2, 3.f, {0, 0, 200, 255});  // nearer: in front
  PaintPart(v, {25, 25, 8, 8}, 3, 5.f, {0, 200, 0, 255});    // the body's depth, painted later: a decal
  EXPECT_EQ(PartOrder(v), (std::vector<int>{1, 2, 3}));
  // Part 2 painted first but nearer still comes after (in front of) part 1.
  ViewRender w = BlankView(40);
  PaintPart(w, {0, 0, 40, 40}, 2, 5.f, {200, 0, 0, 255});
  PaintPart(w, {10, 10, 10, 10}, 1, 3.f, {0, 0, 200, 255});
  EXPECT_EQ(PartOrder(w), (std::vector<int>{2, 1}));
}

// ClusterPartColors: a solid part (flat shading) is its fill colour, one layer; a part of two
// colours (toon shading, imported views) is two layers, the larger at the bottom, each pixel on
// the layer of its colour; a gradient gets more, finer layers.
TEST(Vectorize, ClusterPartColorsFindsOneLayerPerColour) {
  ViewRender v = BlankView(40);
  PaintPart(v, {0, 0, 24, 40}, 1, 5.f, {200, 30, 30, 255});
  PaintPart(v, {24, 0, 16, 40}, 1, 5.f, {30, 30, 200, 255});
  const cv::Rect box(0, 0, 40, 40);
  const cv::Mat visible = v.labels(box) == 1;
  const Part part = SolidPart(1, Rgb{200, 30, 30});
  VectorizeOptions trusted;
  const vectorize_internal::PartColors solid = vectorize_internal::ClusterPartColors(v, part, false, visible, box, 1600, trusted);
  ASSERT_EQ(solid.clusters.size(), 1u);
  EXPECT_LT(DeltaE2000(solid.clusters[0].center, ToLab(Rgb{200, 30, 30})), 0.5);
  EXPECT_EQ(cv::countNonZero(solid.layer_of == 0), 1600);

  VectorizeOptions measured;
  measured.trust_part_colors = false;
  const vectorize_internal::PartColors two = vectorize_internal::ClusterPartColors(v, part, false, visible, box, 1600, measured);
  ASSERT_EQ(two.clusters.size(), 2u);
  EXPECT_LT(DeltaE2000(two.clusters[0].center, ToLab(Rgb{200, 30, 30})), 1.0);  // the larger, at the bottom
  EXPECT_LT(DeltaE2000(two.clusters[1].center, ToLab(Rgb{30, 30, 200})), 1.0);
  EXPECT_EQ(cv::countNonZero(two.layer_of(cv::Rect(0, 0, 24, 40)) == 0), 24 * 40);
  EXPECT_EQ(cv::countNonZero(two.layer_of(cv::Rect(24, 0, 16, 40)) == 1), 16 * 40);

  ViewRender ramp = BlankView(64);
  for (int x = 0; x < 64; ++x) PaintPart(ramp, {x, 0, 1, 64}, 1, 5.f, {uint8_t(60 + 3 * x), 40, uint8_t(250 - 3 * x), 255});
  const cv::Mat all = ramp.labels == 1;
  const auto plain = vectorize_internal::ClusterPartColors(ramp, part, false, all, {0, 0, 64, 64}, 4096, measured);
  const auto gradient = vectorize_internal::ClusterPartColors(ramp, part, true, all, {0, 0, 64, 64}, 4096, measured);
  EXPECT_LE(int(plain.clusters.size()), measured.max_layers);
  EXPECT_GT(gradient.clusters.size(), plain.clusters.size());
  EXPECT_LE(int(gradient.clusters.size()), measured.gradient_max_layers);
}

// VectorizeView end to end: two parts, the nearer drawn over the farther; the written SVG
// rendered back covers each part's pixels (IoU >= 0.97 per part, by colour) and lists the parts
// back to front.
TEST(Vectorize, VectorizeViewTracesEachPartAndStacksThem) {
  const int size = 96;
  ViewRender v = BlankView(size);
  cv::Mat body = cv::Mat::zeros(size, size, CV_8U), eye = body.clone();
  cv::circle(body, {48, 48}, 36, 255, cv::FILLED, cv::LINE_8);
  cv::rectangle(eye, cv::Rect(30, 30, 24, 18), 255, cv::FILLED);
  v.rgba.setTo(cv::Scalar(220, 40, 40, 255), body);
  v.labels.setTo(1, body);
  v.depth.setTo(5.f, body);
  v.rgba.setTo(cv::Scalar(40, 40, 220, 255), eye);
  v.labels.setTo(2, eye);
  v.depth.setTo(3.f, eye);
  const std::vector<Part> parts = {SolidPart(1, Rgb{220, 40, 40}), SolidPart(2, Rgb{40, 40, 220})};
  const VectorView traced = VectorizeView(v, parts, VectorizeOptions{});
  ASSERT_EQ(traced.parts.size(), 2u);
  EXPECT_EQ(traced.parts[0].label, 1);  // back to front
  EXPECT_EQ(traced.parts[1].label, 2);
  const std::string svg = WriteViewSvg(traced, parts);
  const cv::Mat back = SvgRenderer(ParseSvg(svg, "view.svg", LoadOptions{}), size).RenderDocument();
  for (const Part& p : parts) {
    cv::Mat ours(size, size, CV_8U, cv::Scalar(0));
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const cv::Vec4b c = back.at<cv::Vec4b>(y, x);
        const int d = std::abs(c[0] - p.color.r) + std::abs(c[1] - p.color.g) + std::abs(c[2] - p.color.b);
        ours.at<uint8_t>(y, x) = c[3] >= 128 && d < 60 ? 255 : 0;
      }
    const cv::Mat truth = v.labels == p.label;
    const double iou = double(cv::countNonZero(ours & truth)) / cv::countNonZero(ours | truth);
    EXPECT_GE(iou, 0.97) << p.id;
  }
}

}  // namespace
}  // namespace svg360
