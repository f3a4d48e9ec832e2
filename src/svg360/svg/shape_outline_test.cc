#include "svg360/svg/shape_outline.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>

#include "svg360/svg/document.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/image.h"

namespace svg360 {
namespace {

std::string PathText(const std::vector<CubicContour>& contours) {
  std::string d;
  auto xy = [](PathPoint p) { return std::to_string(p.x) + " " + std::to_string(p.y); };
  for (const CubicContour& c : contours) {
    d += "M" + xy(c.start);
    for (const CubicSegment& s : c.segments) d += "C" + xy(s.control1) + " " + xy(s.control2) + " " + xy(s.end);
    if (c.closed) d += "Z";
  }
  return d;
}

cv::Mat Render(const std::string& body) {
  const std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 40 40\" fill=\"none\" stroke=\"#000\" "
                          "stroke-width=\"1.5\" stroke-linejoin=\"miter\">" + body + "</svg>";
  return SvgRenderer(ParseSvg(svg, "shape.svg", LoadOptions{}), 320).RenderDocument();
}

// Each shape and its outline written as a <path>, both stroked with miter joins and butt caps,
// rendered by librsvg: the same ink (the outline starts where SVG 1.1 §9 says, so a closed
// shape's start needs no join either way).
TEST(ShapeOutline, EveryBasicShapeStrokesAsItsOutline) {
  const char* shapes[] = {
      R"(<rect x="4" y="5" width="30" height="20"/>)",
      R"(<rect x="4" y="5" width="30" height="20" rx="6"/>)",
      R"(<rect x="4" y="5" width="30" height="20" ry="40"/>)",
      R"(<circle cx="20" cy="20" r="12.5"/>)",
      R"(<ellipse cx="20" cy="18" rx="15" ry="7"/>)",
      R"(<line x1="3" y1="4" x2="36px" y2="30"/>)",
      R"(<polyline points="3,4 20,30 36 8 30 33"/>)",
      R"(<polygon points="5 5 35 8 20 34"/>)",
      R"(<path d="M5 30a12 8 20 1 1 28 -6l-4 -18q-10 4 -20 0z"/>)",
  };
  for (const char* shape : shapes) {
    SCOPED_TRACE(shape);
    pugi::xml_document doc;
    ASSERT_TRUE(doc.load_string(shape));
    std::string why;
    const auto outline = ShapeOutline(doc.first_child(), why);
    ASSERT_TRUE(outline.has_value()) << why;
    const cv::Mat original = Render(shape), rewritten = Render("<path d=\"" + PathText(*outline) + "\"/>");
    EXPECT_GE(MaskIou(AlphaMask(original), AlphaMask(rewritten)), 0.995);
    cv::Mat a, b;
    cv::extractChannel(original, a, 3);
    cv::extractChannel(rewritten, b, 3);
    EXPECT_LE(cv::norm(a, b, cv::NORM_L1) / std::max(1, cv::countNonZero(a)), 2.0) << "mean alpha difference";
  }
}

TEST(ShapeOutline, RefusesWhatItCannotPlaceAndDrawsNothingForEmptyShapes) {
  auto outline_of = [](const char* text, std::string& why) {
    pugi::xml_document doc;
    doc.load_string(text);
    return ShapeOutline(doc.first_child(), why);
  };
  std::string why;
  EXPECT_FALSE(outline_of(R"(<rect x="0" y="0" width="50%" height="4"/>)", why).has_value());
  EXPECT_NE(why.find("width=\"50%\" is not in user units"), std::string::npos) << why;
  EXPECT_FALSE(outline_of(R"(<text>hi</text>)", why).has_value());
  EXPECT_NE(why.find("<text> has no outline"), std::string::npos) << why;
  EXPECT_FALSE(outline_of(R"(<path d="M0 0L#"/>)", why).has_value());
  EXPECT_NE(why.find("path data"), std::string::npos) << why;
  EXPECT_TRUE(outline_of(R"(<rect width="0" height="5"/>)", why)->empty());
  EXPECT_TRUE(outline_of(R"(<circle r="0"/>)", why)->empty());
  EXPECT_TRUE(outline_of(R"(<polyline points="3,4 20,30 36"/>)", why)->empty());  // in error: librsvg draws none
}

}  // namespace
}  // namespace svg360
