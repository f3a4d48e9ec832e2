// Issue 40: a part filled with a gradient is drawn with an SVG gradient in the views where the
// lift carries it near enough affinely (view 0 always), and as bands of flat colour elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <string>

#include "svg360/eval/metrics.h"
#include "svg360/eval/roundtrip.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {
namespace {

namespace fs = std::filesystem;

struct ViewCheck {
  int gradients = 0;       // <linearGradient>/<radialGradient> elements in the view's SVG
  double delta_e = 0;      // its re-render against the view's own render, over the render's foreground
  double alpha_iou = 0;
};

ViewCheck CheckView(const StageResults& r, size_t i, const RunOptions& options) {
  ViewCheck check;
  const std::string svg = WriteViewSvg(r.vectors[i], r.parts);
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_string(svg.c_str()));
  check.gradients = int(doc.select_nodes("//linearGradient | //radialGradient").size());
  const cv::Mat& rendered = r.renders[i].rgba;
  const cv::Mat back = SvgRenderer(ParseSvg(svg, "view.svg", options.input.load), rendered.cols).RenderDocument();
  const cv::Mat mask = AlphaMask(rendered);
  check.delta_e = MeanDeltaE(rendered, back, mask);
  check.alpha_iou = MaskIou(mask, AlphaMask(back));
  return check;
}

TEST(GradientViews, GradientPartsAreSvgGradientsWhereTheLiftCarriesThemAffinely) {
  const auto input = testing::SourceDir() / "tests" / "constructs" / "pair-opacity-gradient.svg";
  RunOptions options;
  options.input.size = 128;
  options.grid = "0/0;30/0;180/0;90/0";
  const StageResults r = RunStages(input, options);
  ASSERT_EQ(r.vectors.size(), 4u);
  const ViewCheck front = CheckView(r, 0, options), turned = CheckView(r, 1, options),
                  back = CheckView(r, 2, options), side = CheckView(r, 3, options);
  // View 0 draws the input's gradient: its stops, and the input's pixels within rounding.
  EXPECT_EQ(front.gradients, 1);
  const std::string view0 = WriteViewSvg(r.vectors[0], r.parts);
  EXPECT_NE(view0.find("stop-color=\"#00b4d8\""), std::string::npos);
  EXPECT_NE(view0.find("stop-color=\"#03045e\""), std::string::npos);
  EXPECT_LE(front.delta_e, 0.3);
  EXPECT_GE(front.alpha_iou, 0.99);
  // Turned by 30 degrees and seen from behind the gradient goes on, fitted to the view.
  EXPECT_EQ(turned.gradients, 1);
  EXPECT_EQ(back.gradients, 1);
  EXPECT_LE(turned.delta_e, 1.5);
  EXPECT_LE(back.delta_e, 1.5);
  // Side-on the ramp curves round the body: bands, as before.
  EXPECT_EQ(side.gradients, 0);
  EXPECT_LE(side.delta_e, 3.0);

  // --gradient-bands: bands everywhere, and view 0 visibly off the smooth ramp.
  RunOptions bands = options;
  bands.vectorize.svg_gradients = false;
  const StageResults b = RunStages(input, bands);
  const ViewCheck banded = CheckView(b, 0, bands);
  EXPECT_EQ(banded.gradients, 0);
  EXPECT_GT(banded.delta_e, front.delta_e + 0.5);
  std::cout << "re-rendered views against their renders, mean CIEDE2000: front " << front.delta_e << " (bands "
            << banded.delta_e << "), yaw 30 " << turned.delta_e << ", yaw 180 " << back.delta_e << ", yaw 90 (bands) "
            << side.delta_e << "\n";
}

// Issue 40 §4: a glow (a radial gradient fading to transparent, mostly outside the body it
// lies over) is a see-through body of its own in front of the object. The object stays whole
// under it (traced whole beneath it in view 0, its top seen from above); the glow is drawn
// wherever it paints with its gradient's fade, so view 0 is the input.
TEST(GradientViews, AGlowIsDrawnWithItsFadeOverTheBodyWholeUnderIt) {
  const fs::path dir = testing::TempDir("glow");
  const fs::path svg = testing::WriteText(dir, "glow.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 64 64">
    <defs><radialGradient id="g"><stop offset="0" stop-color="#fff7c0" stop-opacity="0.9"/>
      <stop offset="1" stop-color="#fff7c0" stop-opacity="0"/></radialGradient></defs>
    <rect x="14" y="30" width="36" height="28" rx="4" fill="#e86a5a"/>
    <circle cx="32" cy="22" r="20" fill="url(#g)"/></svg>)SVG");
  RunOptions options;
  options.input.size = 128;
  options.grid = "0/0;30/0;0/90";
  const StageResults r = RunStages(svg, options);
  ASSERT_EQ(r.parts.size(), 2u);
  EXPECT_TRUE(r.parts[1].fades);
  EXPECT_FALSE(r.parts[0].fades);
  const auto alpha_of = [&](const VectorView& v) {
    const cv::Mat rgba = SvgRenderer(ParseSvg(WriteViewSvg(v, r.parts), "view.svg", LoadOptions{}), v.size).RenderDocument();
    cv::Mat a;
    cv::extractChannel(rgba, a, 3);
    return a;
  };
  const auto only = [&](size_t i, int label) {
    VectorView v = r.vectors[i];
    std::erase_if(v.parts, [&](const PartVector& p) { return p.label != label; });
    return v;
  };
  // View 0: the body traced whole, its rounded rectangle as the input draws it, not cut where
  // the glow lies over it (the glow's top half covered it before).
  const cv::Mat input_body = SvgRenderer(ParseSvg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 64 64">
    <rect x="14" y="30" width="36" height="28" rx="4" fill="#e86a5a"/></svg>)SVG", "body.svg", LoadOptions{}), 128).RenderDocument();
  cv::Mat input_alpha;
  cv::extractChannel(input_body, input_alpha, 3);
  EXPECT_GE(MaskIou(alpha_of(only(0, 1)) >= 128, input_alpha >= 128), 0.99);
  // The glow: its gradient with the input's stops, over all of its circle (a faint rim at r 19
  // of 20 included), not the half-opaque disk of r 10 it was cut to.
  const std::string view0 = WriteViewSvg(r.vectors[0], r.parts);
  EXPECT_NE(view0.find("<radialGradient"), std::string::npos);
  EXPECT_NE(view0.find("stop-opacity=\"0.9\""), std::string::npos);
  const cv::Mat glow = alpha_of(only(0, 2)) > 0;
  EXPECT_GT(glow.at<uint8_t>(int(22 * 2), int((32 + 18) * 2)), 0);  // 18 units right of its centre
  EXPECT_GT(glow.at<uint8_t>(int((22 + 18) * 2), int(32 * 2)), 0);  // 18 below, over the body
  // Turned by 30 degrees the glow keeps its gradient; from above the body's top shows.
  EXPECT_NE(WriteViewSvg(r.vectors[1], r.parts).find("<radialGradient"), std::string::npos);
  EXPECT_TRUE(std::any_of(r.vectors[2].parts.begin(), r.vectors[2].parts.end(), [](const PartVector& p) { return p.label == 1; }));
  const fs::path out = dir / "family";
  RunPipeline(svg, out, options);
  const nlohmann::json front = EvaluateFamily(out)["front"];
  EXPECT_GE(front["alpha_iou"].get<double>(), 0.98);
  EXPECT_LE(front["mean_delta_e2000_foreground"].get<double>(), 1.0);
}

}  // namespace
}  // namespace svg360
