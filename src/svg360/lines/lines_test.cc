#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "svg360/lines/lines.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

// A thick round-capped polyline, as a stroke renders.
cv::Mat StrokeMask(const std::vector<cv::Point>& points, int width, cv::Size size = {400, 400}) {
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  for (size_t i = 0; i + 1 < points.size(); ++i) cv::line(mask, points[i], points[i + 1], cv::Scalar(255), width, cv::LINE_8);
  for (const cv::Point& p : points) cv::circle(mask, p, width / 2, cv::Scalar(255), cv::FILLED);
  return mask;
}

double Distance(cv::Point2f a, cv::Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(Lines, CentreLineOfAHookIsOneLineFromEndToEnd) {
  // Up a stem, then sharply back down to the right (Tabler's fish-hook barb).
  const std::vector<cv::Point> hook = {{100, 300}, {100, 120}, {180, 200}};
  const auto lines = StrokeCentreLines(StrokeMask(hook, 42), 0.3 * 42, 42);
  ASSERT_EQ(lines.size(), 1u);
  const auto& line = lines[0];
  const double ends = std::min(Distance(line.front(), hook.front()) + Distance(line.back(), hook.back()),
                               Distance(line.front(), hook.back()) + Distance(line.back(), hook.front()));
  EXPECT_LT(ends, 2 * 0.25 * 42) << "each end within a quarter stroke width of its true end";
  // The skeleton forks before the sharp corner; the line still turns at the corner itself.
  double corner = 1e9;
  for (const cv::Point2f& p : line) corner = std::min(corner, Distance(p, hook[1]));
  EXPECT_LT(corner, 0.35 * 42);
}

Drawing DrawingOf(const std::string& svg) {
  InputOptions options;
  return BuildDrawing(ParseSvg(svg, "test.svg", options.load), options);
}

// A ring (a wheel, a plate), a dot inside it, a steam line above it: stroked like a Tabler icon.
const char* kRingDotSteam = R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24" fill="none"
    stroke="currentColor" color="#cc2200" stroke-width="2" stroke-linecap="round" stroke-linejoin="round">
  <circle id="ring" cx="12" cy="14" r="7"/>
  <path id="dot" d="M12 14v.01"/>
  <path id="steam" d="M8 3c1 1 3 1 4 0"/>
</svg>)";

TEST(Lines, StrokedDrawingsTakeTheLinePathAndFilledOnesDoNot) {
  const Drawing lines = DrawingOf(kRingDotSteam);
  EXPECT_DOUBLE_EQ(StrokeInkFraction(lines), 1.0);
  EXPECT_TRUE(UsesLinePath(lines, {}));
  const Drawing fills = DrawingOf(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24">
    <circle id="a" cx="12" cy="12" r="8" fill="#3366cc" stroke="#000" stroke-width="1"/></svg>)");
  EXPECT_FALSE(UsesLinePath(fills, {}));
  LineOptions forced;
  forced.style = DrawingStyle::kLines;
  EXPECT_TRUE(UsesLinePath(fills, forced));
  forced.style = DrawingStyle::kFills;
  EXPECT_FALSE(UsesLinePath(lines, forced));
  EXPECT_THROW(ValueNamed(kDrawingStyleNames, "outline", "--style"), InputError);
}

TEST(Lines, EnclosedRegionsBecomeBodiesAndOtherStrokesStayLines) {
  Drawing drawing = DrawingOf(kRingDotSteam);
  const LineDrawing lines = SolidifyLines(drawing, {});
  ASSERT_EQ(lines.parts.size(), 3u);
  ASSERT_EQ(drawing.parts.size(), 3u);
  EXPECT_EQ(lines.input_paths, 3);
  EXPECT_NEAR(lines.width_px, 2 * 512 / 24.0, 1e-9);
  // Bodies first: the ring's disc, grown to the stroke's centre line (radius 7 units).
  EXPECT_EQ(lines.parts[0].role, LineRole::kBody);
  EXPECT_EQ(drawing.parts[0].id, "ring");
  const double unit = 512 / 24.0;
  EXPECT_NEAR(double(drawing.parts[0].coverage_area), CV_PI * std::pow(7 * unit, 2), 0.03 * CV_PI * std::pow(7 * unit, 2));
  // The dot lies on the disc (a decal), the steam stands free; both keep their element ids and
  // the input's stroke, currentColor resolved through `color`.
  std::map<std::string, LinePart> by_id;
  for (size_t i = 0; i < drawing.parts.size(); ++i) by_id[drawing.parts[i].id] = lines.parts[i];
  ASSERT_TRUE(by_id.count("dot") && by_id.count("steam"));
  EXPECT_EQ(by_id["dot"].role, LineRole::kDecal);
  EXPECT_EQ(by_id["dot"].host, 1);
  EXPECT_EQ(by_id["steam"].role, LineRole::kFree);
  for (const LinePart& p : lines.parts) {
    EXPECT_EQ(ToHex(p.stroke.color), "#cc2200");
    EXPECT_DOUBLE_EQ(p.stroke.width, 2.0);
    EXPECT_EQ(p.stroke.linecap, "round");
    EXPECT_EQ(p.stroke.linejoin, "round");
  }
  // The original strokes are kept for input.png; the drawing's raster is now solid.
  EXPECT_EQ(cv::countNonZero(AlphaMask(lines.input_raster)) > 0, true);
  EXPECT_GT(drawing.ForegroundPixels(), cv::countNonZero(AlphaMask(lines.input_raster)));
}

// Issue 40 §2: a cart whose frame is stroked and whose wheels are filled circles. Style belongs
// to each element: with --style auto the wheels stay filled parts (kFill) of their own colour
// and shape; --style lines still makes everything lines.
TEST(Lines, FilledElementsAmongStrokesStayFilled) {
  const char* cart = R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24">
    <path id="frame" d="M2 3h3l2.5 11h11l2-7H6.5" fill="none" stroke="#222" stroke-width="2" stroke-linecap="round"/>
    <circle id="wheel" cx="9" cy="19" r="2" fill="#a33"/><circle id="wheel2" cx="17" cy="19" r="2" fill="#a33"/></svg>)";
  Drawing drawing = DrawingOf(cart);
  ASSERT_TRUE(UsesLinePath(drawing, {}));
  const LineDrawing lines = SolidifyLines(drawing, {});
  std::map<std::string, std::pair<LinePart, Part>> by_id;
  for (size_t i = 0; i < drawing.parts.size(); ++i) by_id[drawing.parts[i].id] = {lines.parts[i], drawing.parts[i]};
  ASSERT_TRUE(by_id.count("wheel") && by_id.count("wheel2"));
  const double unit = 512 / 24.0;
  for (const char* id : {"wheel", "wheel2"}) {
    const auto& [line, part] = by_id[id];
    EXPECT_EQ(line.role, LineRole::kFill) << id;
    EXPECT_EQ(ToHex(line.fill), "#aa3333");
    EXPECT_EQ(ToHex(part.color), "#aa3333");
    // The disc itself, not a ring around it: pi r^2 with r = 2 units.
    EXPECT_NEAR(double(part.coverage_area), CV_PI * std::pow(2 * unit, 2), 0.05 * CV_PI * std::pow(2 * unit, 2)) << id;
  }
  EXPECT_NE(by_id["frame"].first.role, LineRole::kFill);
  EXPECT_EQ(lines.ToJson()["parts"][drawing.parts.size() - 1]["role"], "fill");
  LineOptions forced;
  forced.style = DrawingStyle::kLines;
  Drawing all_lines = DrawingOf(cart);
  for (const LinePart& p : SolidifyLines(all_lines, forced).parts) EXPECT_NE(p.role, LineRole::kFill);
}

TEST(Lines, CentreLineOfAStraightStrokeReachesItsEnds) {
  const std::vector<cv::Point> bar = {{60, 200}, {340, 200}};
  const auto lines = StrokeCentreLines(StrokeMask(bar, 40), 12, 40);
  ASSERT_EQ(lines.size(), 1u);
  const double ends = std::min(Distance(lines[0].front(), bar[0]) + Distance(lines[0].back(), bar[1]),
                               Distance(lines[0].front(), bar[1]) + Distance(lines[0].back(), bar[0]));
  EXPECT_LT(ends, 2 * 4.0) << "thinning eats into free ends; they are moved back to within 4 px";
  for (const cv::Point2f& p : lines[0]) EXPECT_NEAR(p.y, 200.5, 1.5);
}

TEST(Lines, ADotIsOnePoint) {
  const auto lines = StrokeCentreLines(StrokeMask({{200, 200}}, 42), 12, 42);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_LT(Distance(lines[0].front(), {200, 200}), 2.0);
}

}  // namespace
}  // namespace svg360
