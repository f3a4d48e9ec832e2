#include "svg360/svg/path_data.h"

#include <gtest/gtest.h>

#include <cmath>

#include "svg360/util/error.h"

namespace svg360 {
namespace {

void ExpectPoint(PathPoint p, double x, double y) {
  EXPECT_NEAR(p.x, x, 1e-12);
  EXPECT_NEAR(p.y, y, 1e-12);
}

std::string ErrorOf(const std::string& d) {
  try {
    ParsePathData(d, "view.svg");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PathData, ReadsWhatOurTracerWritesWithTheirControls) {
  // potrace's curves as vectorize writes them: absolute M, C, L, Z and a second subpath.
  const auto contours = ParsePathData("M1 2C3 4 5 6 7 8L9 10ZM20 20L30 20L30 30Z", "v");
  ASSERT_EQ(contours.size(), 2u);
  EXPECT_TRUE(contours[0].closed);
  ExpectPoint(contours[0].start, 1, 2);
  ASSERT_EQ(contours[0].segments.size(), 2u);
  ExpectPoint(contours[0].segments[0].control1, 3, 4);
  ExpectPoint(contours[0].segments[0].control2, 5, 6);
  ExpectPoint(contours[0].segments[0].end, 7, 8);
  // A line's controls sit on its ends.
  ExpectPoint(contours[0].segments[1].control1, 7, 8);
  ExpectPoint(contours[0].segments[1].control2, 9, 10);
  ASSERT_EQ(contours[1].segments.size(), 2u);
  ExpectPoint(contours[1].segments[1].end, 30, 30);
}

TEST(PathData, RelativeShortAndImplicitCommandsFollowTheGrammar) {
  // m then implicit l; h/v; s reflects the last cubic control; compact numbers "1.5.5" and "-1-1".
  const auto c = ParsePathData("m10 10 5 0h5v5c0 5 -3 5 -5 5s-5 0 -5-5 1.5.5 1 1z m1 1l1e1 0", "v");
  ASSERT_EQ(c.size(), 2u);
  const auto& s = c[0].segments;
  ASSERT_EQ(s.size(), 6u);
  ExpectPoint(s[0].end, 15, 10);
  ExpectPoint(s[1].end, 20, 10);
  ExpectPoint(s[2].end, 20, 15);
  ExpectPoint(s[3].end, 15, 20);
  ExpectPoint(s[4].control1, 13, 20);  // the reflection of the last control (17, 20) about (15, 20)
  ExpectPoint(s[4].end, 10, 15);
  ExpectPoint(s[5].control2, 11.5, 15.5);
  ExpectPoint(s[5].end, 11, 16);
  // m after z is relative to the closed subpath's start.
  ExpectPoint(c[1].start, 11, 11);
  ExpectPoint(c[1].segments[0].end, 21, 11);
  EXPECT_FALSE(c[1].closed);
}

TEST(PathData, QuadraticsBecomeTheSameCurveAsCubics) {
  const auto c = ParsePathData("M0 0Q3 6 6 0T12 0", "v");
  ASSERT_EQ(c[0].segments.size(), 2u);
  ExpectPoint(c[0].segments[0].control1, 2, 4);
  ExpectPoint(c[0].segments[0].control2, 4, 4);
  // T reflects the quadratic control (3, 6) about (6, 0): (9, -6).
  ExpectPoint(c[0].segments[1].control1, 8, -4);
  ExpectPoint(c[0].segments[1].control2, 10, -4);
}

// The largest distance from `centre` of points along the contour's cubics, minus `radius`, and
// the smallest: how far the cubics stray from a circle.
std::pair<double, double> RadialError(const CubicContour& c, PathPoint centre, double radius) {
  double most = -1e9, least = 1e9;
  PathPoint from = c.start;
  for (const CubicSegment& s : c.segments) {
    for (int k = 0; k <= 32; ++k) {
      const double t = k / 32.0, u = 1 - t;
      const double x = u * u * u * from.x + 3 * u * u * t * s.control1.x + 3 * u * t * t * s.control2.x + t * t * t * s.end.x;
      const double y = u * u * u * from.y + 3 * u * u * t * s.control1.y + 3 * u * t * t * s.control2.y + t * t * t * s.end.y;
      const double r = std::hypot(x - centre.x, y - centre.y) - radius;
      most = std::max(most, r), least = std::min(least, r);
    }
    from = s.end;
  }
  return {most, least};
}

TEST(PathData, ArcsBecomeCubicsOnTheirEllipse) {
  // Tabler's circle: two half arcs, flags without separators in the second.
  const auto c = ParsePathData("M3 12a9 9 0 1 0 18 0a9 9 0 1 0 -18 0", "v");
  ASSERT_EQ(c.size(), 1u);
  ASSERT_EQ(c[0].segments.size(), 4u);  // two quarter turns per half
  ExpectPoint(c[0].segments[1].end, 21, 12);
  ExpectPoint(c[0].segments[3].end, 3, 12);
  const auto [most, least] = RadialError(c[0], {12, 12}, 9);
  EXPECT_LT(most, 9 * 3e-4);
  EXPECT_GT(least, -9 * 3e-4);
  // Sweep 0 from (3, 12) to (21, 12) passes below the centre (y grows downwards): through (12, 21).
  ExpectPoint(c[0].segments[0].end, 12, 21);
  // Radii too small to reach are scaled up (a half circle of radius 5 here); compact flags "01".
  const auto small = ParsePathData("M0 0A1 1 0 0110 0", "v");
  ASSERT_EQ(small[0].segments.size(), 2u);
  ExpectPoint(small[0].segments[0].end, 5, -5);
  EXPECT_LT(RadialError(small[0], {5, 0}, 5).first, 5 * 3e-4);
  // A rotated ellipse's end lands exactly; a zero radius is a line; equal ends draw nothing.
  const auto rotated = ParsePathData("M0 0a4 2 30 1 1 3 1", "v");
  ExpectPoint(rotated[0].segments.back().end, 3, 1);
  const auto line = ParsePathData("M0 0A0 3 0 0 1 4 4", "v");
  ASSERT_EQ(line[0].segments.size(), 1u);
  ExpectPoint(line[0].segments[0].control1, 0, 0);
  EXPECT_EQ(ParsePathData("M1 1A3 3 0 0 1 1 1", "v")[0].segments.size(), 0u);
}

TEST(PathData, RefusesMalformedDataNamingTheFile) {
  EXPECT_EQ(ParsePathData("", "v").size(), 0u);
  EXPECT_NE(ErrorOf("L1 2").find("view.svg: path data: path data must begin with M"), std::string::npos);
  EXPECT_NE(ErrorOf("M1").find("a number is missing"), std::string::npos);
  EXPECT_NE(ErrorOf("M1 2 A1 1 0 2 1 3 4").find("an arc flag must be 0 or 1"), std::string::npos);
  EXPECT_NE(ErrorOf("M1 2 X").find("unknown command 'X'"), std::string::npos);
  EXPECT_NE(ErrorOf("M1 2 L#").find("a number is missing"), std::string::npos);
}

}  // namespace
}  // namespace svg360
