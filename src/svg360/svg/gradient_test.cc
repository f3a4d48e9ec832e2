#include "svg360/svg/gradient.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "svg360/svg/drawing.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

void ExpectAffine(const Affine2& m, const Affine2& want) {
  EXPECT_NEAR(m.a, want.a, 1e-9);
  EXPECT_NEAR(m.b, want.b, 1e-9);
  EXPECT_NEAR(m.c, want.c, 1e-9);
  EXPECT_NEAR(m.d, want.d, 1e-9);
  EXPECT_NEAR(m.e, want.e, 1e-9);
  EXPECT_NEAR(m.f, want.f, 1e-9);
}

TEST(Gradient, TransformListsComposeLeftToRight) {
  ExpectAffine(*ParseTransformList("translate(10,20) scale(2)"), {2, 0, 0, 2, 10, 20});
  ExpectAffine(*ParseTransformList(" matrix(1 2 3 4 5 6) "), {1, 2, 3, 4, 5, 6});
  // rotate(90 1 1) maps (2, 1) to (1, 2).
  const cv::Point2d p = ParseTransformList("rotate(90 1 1)")->Apply(2, 1);
  EXPECT_NEAR(p.x, 1, 1e-9);
  EXPECT_NEAR(p.y, 2, 1e-9);
  ExpectAffine(*ParseTransformList("skewX(45)"), {1, 0, 1, 1, 0, 0});
  ExpectAffine(*ParseTransformList(""), {});
  EXPECT_FALSE(ParseTransformList("translate(1"));
  EXPECT_FALSE(ParseTransformList("spin(3)"));
  EXPECT_FALSE(ParseTransformList("rotate(1, 2)"));
  const Affine2 m{2, 1, -1, 3, 4, 5};
  ExpectAffine(m * m.Inverse(), {});
}

TEST(Gradient, ParameterAndSpreadFollowSvg) {
  GradientGeometry linear;
  linear.stops = {{0, {0, 0, 0}, 1}, {1, {200, 100, 0}, 0.5}};
  EXPECT_NEAR(linear.Parameter(0.25, 7), 0.25, 1e-12);
  EXPECT_NEAR(linear.ColorAt(0.5)[0], 100, 1e-9);
  EXPECT_NEAR(linear.ColorAt(0.5)[3], 255 * 0.75, 1e-9);
  EXPECT_NEAR(linear.ColorAt(1.5)[0], 200, 1e-9);  // pad
  linear.spread = GradientGeometry::Spread::kReflect;
  EXPECT_NEAR(linear.ColorAt(1.25)[0], 150, 1e-9);
  linear.spread = GradientGeometry::Spread::kRepeat;
  EXPECT_NEAR(linear.ColorAt(1.25)[0], 50, 1e-9);
  GradientGeometry radial;
  radial.type = GradientGeometry::Type::kRadial;
  EXPECT_NEAR(radial.Parameter(0.5 + 0.25, 0.5), 0.5, 1e-12);  // centred: distance / r
  radial.fx = 0.25;  // a focus off centre: t = 0 at the focus, 1 on the circle
  EXPECT_NEAR(radial.Parameter(0.25, 0.5), 0, 1e-12);
  EXPECT_NEAR(radial.Parameter(1.0, 0.5), 1, 1e-12);
  EXPECT_NEAR(radial.Parameter(0.5, 0.0), 1, 1e-12);
}

// Every gradient construct of the suite resolves to a geometry that reproduces librsvg's own
// rendering of its element (what BuildDrawing requires before the views draw it as a gradient).
TEST(Gradient, ConstructGradientsMatchLibrsvg) {
  const std::filesystem::path dir = testing::SourceDir() / "tests/constructs";
  for (const char* name : {"linear-gradient.svg", "radial-gradient-spread.svg", "gradient-stop-opacity.svg",
                           "pair-opacity-gradient.svg", "gradients-under-transforms.svg"}) {
    SCOPED_TRACE(name);
    InputOptions options;
    options.size = 256;
    const Drawing drawing = LoadDrawing(dir / name, options);
    int gradients = 0;
    for (size_t i = 0; i < drawing.parts.size(); ++i) {
      const Part& part = drawing.parts[i];
      if (part.fill.kind != Paint::Kind::kGradient) continue;
      ++gradients;
      ASSERT_TRUE(part.gradient) << part.id;
      const GradientMatch match = MatchGradient(*part.gradient, part.opacity, drawing.layers[i].rgba, drawing.layers[i].roi);
      EXPECT_GT(match.pixels, 100);
      EXPECT_LT(match.mean_delta_e, 0.6) << part.id;
      EXPECT_LT(match.mean_alpha_error, 2.0) << part.id;
    }
    EXPECT_GE(gradients, 1);
  }
}

}  // namespace
}  // namespace svg360
