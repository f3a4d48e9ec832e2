// The Lottie export played by an independent player: Debian's rlottie renders every frame, which
// must match librsvg's rendering of the view SVG it came from, and the raster that view was
// traced from.
#include "svg360/pipeline/lottie.h"

#include <gtest/gtest.h>
#include <rlottie.h>

#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "svg360/color/color.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/pipeline/sprites.h"
#include "svg360/svg/document.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {
namespace {

// Frame `frame` as rlottie draws it, as straight RGBA.
cv::Mat RenderWithRlottie(const std::string& json, size_t frame, int size) {
  std::unique_ptr<rlottie::Animation> animation = rlottie::Animation::loadFromData(json, "svg360-test", "", false);
  if (!animation) throw std::runtime_error("rlottie refused the animation");
  std::vector<uint32_t> argb(size_t(size) * size, 0);
  animation->renderSync(frame, rlottie::Surface(argb.data(), size, size, size * 4));
  cv::Mat rgba(size, size, CV_8UC4);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const uint32_t p = argb[size_t(y) * size + x];  // premultiplied ARGB32
      const int a = int(p >> 24);
      const auto straight = [a](uint32_t c) { return uint8_t(a ? std::min(255, int(c * 255 + a / 2) / a) : 0); };
      rgba.at<cv::Vec4b>(y, x) = cv::Vec4b(straight((p >> 16) & 255), straight((p >> 8) & 255), straight(p & 255), uint8_t(a));
    }
  return rgba;
}

cv::Mat RenderSvg(const std::string& svg, int size) {
  return SvgRenderer(ParseSvg(svg, "view.svg", LoadOptions{}), size).RenderDocument();
}

struct FrameMatch {
  double alpha_iou = 0;
  double mean_delta_e = 0;  // ΔE00 of the straight colours where both are opaque (alpha >= 128)
};

FrameMatch Compare(const cv::Mat& got, const cv::Mat& want) {
  cv::Mat got_alpha, want_alpha;
  cv::extractChannel(got, got_alpha, 3);
  cv::extractChannel(want, want_alpha, 3);
  FrameMatch m;
  m.alpha_iou = MaskIou(got_alpha >= 128, want_alpha >= 128);
  std::unordered_map<uint64_t, double> cache;
  double sum = 0;
  int64_t count = 0;
  for (int y = 0; y < got.rows; ++y)
    for (int x = 0; x < got.cols; ++x) {
      const cv::Vec4b a = got.at<cv::Vec4b>(y, x), b = want.at<cv::Vec4b>(y, x);
      if (a[3] < 128 || b[3] < 128) continue;
      const uint64_t key = uint64_t(a[0]) << 40 | uint64_t(a[1]) << 32 | uint64_t(a[2]) << 24 | b[0] << 16 | b[1] << 8 | b[2];
      auto [it, fresh] = cache.try_emplace(key, 0.0);
      if (fresh) it->second = DeltaE2000(Rgb{a[0], a[1], a[2]}, Rgb{b[0], b[1], b[2]});
      sum += it->second;
      ++count;
    }
  m.mean_delta_e = count ? sum / count : 0;
  return m;
}

// A 64-unit view at 128 px: a red square with a square hole (even-odd), a half-transparent part,
// and a blue round-capped stroke.
VectorView HandMadeView(std::vector<Part>& parts) {
  parts = {Part{}, Part{}};
  parts[0].id = "p001";
  parts[0].name = "body";
  parts[1].id = "p002";
  VectorView view;
  view.size = 128;
  view.frame.origin_x = -10;
  view.frame.origin_y = 5;
  view.frame.units_per_pixel = 0.5;
  PartVector body;
  body.label = 1;
  body.layers.push_back({Rgb{200, 30, 40}, {{"M0 10L40 10L40 50L0 50Z", 0}, {"M10 20L30 20L30 40L10 40Z", 0}}});
  body.strokes.push_back({Rgb{20, 40, 220}, 1.0, 3.0, "round", "round", {"M-5 60C10 55 30 65 50 60"}});
  PartVector glass;
  glass.label = 2;
  glass.opacity = 0.6;  // alpha 153, clear of the 128 threshold the IoU is taken at
  glass.layers.push_back({Rgb{30, 160, 60}, {{"M25 5C40 5 50 15 50 30C50 45 40 50 25 50Z", 0}}});
  view.parts = {body, glass};
  return view;
}

TEST(Lottie, HasTheFormatsRequiredFieldsAndNamedLayers) {
  std::vector<Part> parts;
  const VectorView view = HandMadeView(parts);
  const nlohmann::ordered_json a = LottieAnimation({&view, &view}, parts, "cup", LottieOptions{});
  for (const char* key : {"v", "fr", "ip", "op", "w", "h", "layers"}) EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_EQ(a["op"], 2);
  EXPECT_EQ(a["w"], 128);
  EXPECT_EQ(a["nm"], "cup");
  ASSERT_EQ(a["layers"].size(), 4u);
  // Front first: the glass (named by its id), then the body (by its name); each for one frame.
  EXPECT_EQ(a["layers"][0]["nm"], "p002");
  EXPECT_EQ(a["layers"][1]["nm"], "body");
  EXPECT_EQ(a["layers"][1]["cl"], "part-p001");
  EXPECT_EQ(a["layers"][2]["ip"], 1);
  EXPECT_EQ(a["layers"][2]["op"], 2);
  // The body: its stroke group on top of its fill group; the fill's two squares in pixels.
  const nlohmann::ordered_json& shapes = a["layers"][1]["shapes"];
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[0]["it"][1]["ty"], "st");
  EXPECT_EQ(shapes[0]["it"][1]["w"]["k"], 6.0);
  const nlohmann::ordered_json& fill = shapes[1]["it"];
  EXPECT_EQ(fill[2]["ty"], "fl");
  EXPECT_EQ(fill[2]["r"], 2);
  EXPECT_EQ(fill[0]["ks"]["k"]["v"][0], nlohmann::ordered_json({20, 10}));
  EXPECT_EQ(fill[0]["ks"]["k"]["v"].size(), 4u);  // the closing line back to the start adds no vertex
  EXPECT_EQ(a["layers"][0]["shapes"][0]["it"][1]["o"]["k"], 60.0);
  EXPECT_THROW(LottieAnimation({}, parts, "cup", LottieOptions{}), InputError);
  LottieOptions bad;
  bad.fps = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(Lottie, RlottieDrawsWhatLibrsvgDrawsOfTheViewSvg) {
  std::vector<Part> parts;
  const VectorView view = HandMadeView(parts);
  const std::string json = LottieAnimation({&view}, parts, "cup", LottieOptions{}).dump();
  const FrameMatch m = Compare(RenderWithRlottie(json, 0, 128), RenderSvg(WriteViewSvg(view, parts), 128));
  EXPECT_GE(m.alpha_iou, 0.98);
  EXPECT_LE(m.mean_delta_e, 2.0);
}

// Every frame of every dev and line family's pitch-0 ring (24 views of the default grid, at 512
// px): fills, and strokes with their caps and joins.
TEST(Lottie, EveryFrameOfTheDevAndLineFamiliesMatchesItsView) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  SVG360_SKIP_WITHOUT_SHARED_DATA("lines");
  RunOptions options;
  double worst_iou = 1, worst_delta_e = 0, worst_raster_iou = 1, worst_raster_delta_e = 0;
  size_t frames = 0, total_bytes = 0, families = 0;
  std::vector<std::filesystem::path> svgs = testing::SharedSvgs("dev");
  for (const auto& line_icon : testing::SharedSvgs("lines")) svgs.push_back(line_icon);
  for (const auto& svg : svgs) {
    const StageResults r = RunStages(svg, options);
    std::vector<const VectorView*> ring;
    std::vector<const cv::Mat*> rendered;  // what each view was traced from
    for (size_t i : RingViews(r.views, 0, "--lottie-pitch")) {
      ring.push_back(&r.vectors[i]);
      rendered.push_back(&r.renders[i].rgba);
    }
    const std::string json = LottieAnimation(ring, r.parts, svg.stem().string(), LottieOptions{}).dump();
    total_bytes += json.size();
    ++families;
    for (size_t k = 0; k < ring.size(); ++k) {
      const int size = ring[k]->size;
      const cv::Mat played = RenderWithRlottie(json, k, size), view = RenderSvg(WriteViewSvg(*ring[k], r.parts), size);
      // SVG360_LOTTIE_DUMP=DIR: frames 0 and 6 as rlottie plays them beside the view (for docs).
      if (const char* dump = std::getenv("SVG360_LOTTIE_DUMP"); dump && (k == 0 || k == 6)) {
        cv::Mat both;
        cv::hconcat(played, view, both);
        WritePng(std::filesystem::path(dump) / (svg.stem().string() + "_frame" + std::to_string(k) + ".png"), both);
      }
      const FrameMatch m = Compare(played, view);
      EXPECT_GE(m.alpha_iou, 0.98) << svg.filename() << " frame " << k;
      EXPECT_LE(m.mean_delta_e, 2.0) << svg.filename() << " frame " << k;
      worst_iou = std::min(worst_iou, m.alpha_iou);
      worst_delta_e = std::max(worst_delta_e, m.mean_delta_e);
      // Fills: against the raster the view was traced from, the tracing's own error included (a
      // line icon's views are centre lines drawn from its solid render: their reference is the SVG).
      // 2.1: the croissant's gradient bands seen from behind its far end trace at up to 2.02.
      if (r.lines.active) continue;
      const FrameMatch raster = Compare(played, *rendered[k]);
      EXPECT_GE(raster.alpha_iou, 0.98) << svg.filename() << " frame " << k << " against its raster";
      EXPECT_LE(raster.mean_delta_e, 2.1) << svg.filename() << " frame " << k << " against its raster";
      worst_raster_iou = std::min(worst_raster_iou, raster.alpha_iou);
      worst_raster_delta_e = std::max(worst_raster_delta_e, raster.mean_delta_e);
    }
    frames += ring.size();
  }
  std::printf("lottie: %zu families, %zu frames; against the view SVGs worst alpha IoU %.4f, worst mean dE00 %.3f; against "
              "the rasters they were traced from %.4f, %.3f; mean %.0f bytes per family\n",
              families, frames, worst_iou, worst_delta_e, worst_raster_iou, worst_raster_delta_e,
              double(total_bytes) / std::max<size_t>(1, families));
}

}  // namespace
}  // namespace svg360
