// Issue 40: a part filled with a gradient is drawn with an SVG gradient in the views where the
// lift carries it near enough affinely (view 0 always), and as bands of flat colour elsewhere.
#include <gtest/gtest.h>

#include <iostream>
#include <pugixml.hpp>
#include <string>

#include "svg360/eval/roundtrip.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {
namespace {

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

}  // namespace
}  // namespace svg360
