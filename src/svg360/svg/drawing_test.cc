#include "svg360/svg/drawing.h"

#include <gtest/gtest.h>

#include "svg360/color/color.h"

#include <cstdlib>

#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360 {
namespace {

Drawing FromText(const std::string& text, int size = 100, PartMode mode = PartMode::kElements) {
  InputOptions options;
  options.size = size;
  options.parts = mode;
  return BuildDrawing(ParseSvg(text, "test.svg", options.load), options);
}

int64_t Count(const cv::Mat& labels, int label) { return cv::countNonZero(labels == label); }

TEST(Drawing, OverlappingShapesGiveExactPartMapCounts) {
  // Pixel-aligned rectangles (1 unit = 1 px): no antialiasing, so counts are exact.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="10" width="50" height="40" fill="#ff0000"/>
      <rect x="40" y="30" width="30" height="30" fill="#0000ff"/>
      <rect x="0" y="90" width="10" height="10" fill="#00ff00" opacity="0.4"/></svg>)SVG");
  ASSERT_EQ(d.parts.size(), 3u);
  EXPECT_EQ(d.parts[0].visible_area, 50 * 40 - 20 * 20);
  EXPECT_EQ(d.parts[0].coverage_area, 50 * 40);  // its full mask, also where hidden
  EXPECT_EQ(d.parts[1].visible_area, 30 * 30);
  EXPECT_EQ(d.parts[2].visible_area, 100);
  EXPECT_NEAR(d.parts[2].opacity, 0.4, 1e-9);
  EXPECT_EQ(Count(d.part_map, 0), 100 * 100 - 1600 - 900 - 100);
  EXPECT_EQ(d.parts[0].bbox, cv::Rect(10, 10, 50, 40));
  // Palette by visible area: red 1600, blue 900, green 100.
  ASSERT_EQ(d.palette.size(), 3u);
  EXPECT_EQ(d.palette[0].color, (Rgb{255, 0, 0}));
  EXPECT_EQ(d.palette[1].color, (Rgb{0, 0, 255}));
}

TEST(Drawing, SemiTransparentPartOnTopLosesWhereItContributesLess) {
  // A 30 % opaque square on an opaque one: contribution 0.3 vs 0.7, so the bottom part wins.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect width="50" height="50" fill="#ff0000"/>
      <rect x="25" width="50" height="50" fill="#0000ff" fill-opacity="0.3"/></svg>)SVG");
  EXPECT_EQ(d.parts[0].visible_area, 50 * 50);
  EXPECT_EQ(d.parts[1].visible_area, 25 * 50);
}

TEST(Drawing, NestedTransformsUseAndStrokeOnly) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <defs><rect id="tile" width="10" height="10" fill="#336699"/></defs>
      <g transform="translate(20 20)"><g transform="scale(2)"><rect width="10" height="10" fill="#ff8800"/></g></g>
      <use href="#tile" x="70" y="70"/>
      <rect x="5" y="60" width="20" height="20" fill="none" stroke="#000000" stroke-width="2"/></svg>)SVG");
  ASSERT_EQ(d.parts.size(), 3u);
  EXPECT_EQ(d.parts[0].bbox, cv::Rect(20, 20, 20, 20));
  EXPECT_EQ(d.parts[0].visible_area, 400);
  EXPECT_EQ(d.parts[1].tag, "use");
  EXPECT_EQ(d.parts[1].bbox, cv::Rect(70, 70, 10, 10));
  EXPECT_EQ(d.parts[1].color, (Rgb{0x33, 0x66, 0x99}));
  ASSERT_TRUE(d.parts[2].stroke.has_value());
  EXPECT_EQ(d.parts[2].color, (Rgb{0, 0, 0}));
  // Stroke ring of a 20x20 square, width 2 centred on the edge: 22^2 - 18^2 px.
  EXPECT_EQ(d.parts[2].visible_area, 22 * 22 - 18 * 18);
}

TEST(Drawing, GradientPartHasMeanColourAndStopsInPalette) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <defs><linearGradient id="g" x1="0" x2="1"><stop offset="0" stop-color="#000000"/><stop offset="1" stop-color="#ffffff"/></linearGradient></defs>
      <rect width="100" height="100" fill="url(#g)"/></svg>)SVG");
  ASSERT_EQ(d.parts.size(), 1u);
  EXPECT_EQ(d.parts[0].fill.kind, Paint::Kind::kGradient);
  EXPECT_NEAR(d.parts[0].color.r, 128, 6);  // mean of a black-to-white ramp
  ASSERT_EQ(d.palette.size(), 2u);
}

// Issue 40: what the attributes do not say. A <style> sheet's rules are rendered by librsvg but
// not resolved here, so such parts take their rendered colour (and say so); an element that
// draws markers is flagged (its arrowheads are shapes, not its stroke).
TEST(Drawing, StyleSheetColoursAreMeasuredAndMarkersFlagged) {
  const Drawing sheet = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <style>.a { fill: #2a9d8f }</style><rect class="a" x="10" y="10" width="80" height="80"/></svg>)SVG");
  ASSERT_EQ(sheet.parts.size(), 1u);
  EXPECT_TRUE(sheet.parts[0].color_measured);
  EXPECT_LT(DeltaE2000(sheet.parts[0].color, Rgb{0x2a, 0x9d, 0x8f}), 1.0) << ToHex(sheet.parts[0].color);
  const Drawing plain = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect fill="#2a9d8f" x="10" y="10" width="80" height="80"/></svg>)SVG");
  EXPECT_FALSE(plain.parts[0].color_measured);
  EXPECT_FALSE(plain.parts[0].markers);
  const Drawing arrow = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <defs><marker id="m" viewBox="0 0 10 10" refX="5" refY="5" markerWidth="4" markerHeight="4"><path d="M0 0L10 5L0 10z"/></marker></defs>
      <g marker-end="url(#m)"><path d="M10 90L80 20" fill="none" stroke="#000" stroke-width="6"/></g></svg>)SVG");
  ASSERT_EQ(arrow.parts.size(), 1u);
  EXPECT_TRUE(arrow.parts[0].markers);  // inherited from the group
}

TEST(Drawing, GroupModeMakesOnePartPerTopLevelGroup) {
  const std::string text = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <g><rect width="10" height="10" fill="red"/><rect x="10" width="10" height="10" fill="blue"/></g>
      <circle cx="50" cy="50" r="10"/></svg>)SVG";
  EXPECT_EQ(FromText(text).parts.size(), 3u);
  const Drawing groups = FromText(text, 100, PartMode::kGroups);
  ASSERT_EQ(groups.parts.size(), 2u);
  EXPECT_EQ(groups.parts[0].tag, "g");
  EXPECT_EQ(groups.parts[0].visible_area, 200);
}

TEST(Drawing, ElementLayersAreCroppedAndRefusedPastTheirByteLimit) {
  const std::string svg = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="20" width="30" height="40" fill="#ff0000"/>
      <rect x="50" y="50" width="20" height="10" fill="#0000ff"/>
      <rect x="200" y="200" width="5" height="5" fill="#00ff00"/></svg>)SVG";
  const Drawing d = FromText(svg);
  ASSERT_EQ(d.layers.size(), 2u);  // the off-canvas rect paints nothing and is no part
  EXPECT_EQ(d.layers[0].roi, cv::Rect(10, 20, 30, 40));
  EXPECT_EQ(d.layers[1].roi, cv::Rect(50, 50, 20, 10));
  EXPECT_EQ(d.layers[0].rgba.size(), cv::Size(30, 40));
  EXPECT_EQ(d.layers[0].rgba.at<cv::Vec4b>(0, 0), (cv::Vec4b{255, 0, 0, 255}));  // straight RGBA
  // The two painted layers: 30 x 40 + 20 x 10 pixels of 4 bytes, 5600 bytes, fit in 5600, not
  // in 5599.
  const std::string two = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="20" width="30" height="40" fill="#ff0000"/>
      <rect x="50" y="50" width="20" height="10" fill="#0000ff"/></svg>)SVG";
  InputOptions options;
  options.size = 100;
  options.max_layer_bytes = 5600;
  EXPECT_NO_THROW(BuildDrawing(ParseSvg(two, "test.svg", options.load), options));
  options.max_layer_bytes = 5599;
  EXPECT_THROW(BuildDrawing(ParseSvg(two, "test.svg", options.load), options), InputError);
}

TEST(Drawing, NonSquareCanvasIsCentred) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
      <rect width="200" height="100" fill="red"/></svg>)SVG");
  EXPECT_EQ(d.parts[0].bbox, cv::Rect(0, 25, 100, 50));
}

TEST(Drawing, RasterMatchesRsvgConvert) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const auto svgs = testing::SharedSvgs("dev");
  ASSERT_FALSE(svgs.empty()) << "shared/data/dev not found";
  const fs::path dir = testing::TempDir("rsvg_convert");
  int compared = 0, not_square = 0;
  for (size_t i = 0; i < svgs.size(); ++i) {
    InputOptions options;
    const Drawing d = LoadDrawing(svgs[i], options);
    if (d.doc.view_width != d.doc.view_height) {  // rsvg-convert keeps the aspect ratio
      ++not_square;
      continue;
    }
    const fs::path png = dir / (svgs[i].stem().string() + ".png");
    const std::string command = "rsvg-convert -w 512 -h 512 '" + svgs[i].string() + "' -o '" + png.string() + "'";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const cv::Mat reference = ReadPngRgba(png);
    ASSERT_EQ(reference.size(), d.raster.size());
    // Compare premultiplied values: straight colour is meaningless where alpha is ~0.
    double worst = 0;
    for (int y = 0; y < 512; ++y) {
      for (int x = 0; x < 512; ++x) {
        const cv::Vec4b a = d.raster.at<cv::Vec4b>(y, x), b = reference.at<cv::Vec4b>(y, x);
        worst = std::max(worst, std::abs(double(a[3]) - b[3]));
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[c] * a[3] / 255.0 - b[c] * b[3] / 255.0));
      }
    }
    EXPECT_LE(worst, 2.0) << svgs[i];
    ++compared;
  }
  // Every square dev SVG is compared, and they are most of the set.
  EXPECT_EQ(compared + not_square, int(svgs.size()));
  EXPECT_GE(compared, int(svgs.size()) * 3 / 4) << not_square << " of " << svgs.size() << " are not square";
}

// Every shared SVG loads, and the part map accounts for every foreground pixel exactly once.
void CheckSubset(const std::string& subset) {
  const auto svgs = testing::SharedSvgs(subset);
  ASSERT_FALSE(svgs.empty()) << "shared/data/" << subset << " not found";
  for (const auto& path : svgs) {
    InputOptions options;
    const Drawing d = LoadDrawing(path, options);
    int64_t visible = 0;
    for (const Part& p : d.parts) visible += p.visible_area;
    EXPECT_EQ(visible, d.ForegroundPixels()) << path;
    EXPECT_GT(d.parts.size(), 0u) << path;
    EXPECT_GT(d.palette.size(), 0u) << path;
  }
}
TEST(Drawing, EveryDevSvgLoadsAndPartAreasSumToForeground) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  CheckSubset("dev");
}
TEST(Drawing, EveryStressSvgLoadsAndPartAreasSumToForeground) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("stress");
  CheckSubset("stress");
}

}  // namespace
}  // namespace svg360
