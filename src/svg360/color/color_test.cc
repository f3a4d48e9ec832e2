#include "svg360/color/color.h"

#include <gtest/gtest.h>

namespace svg360 {
namespace {

TEST(Color, ParsesHexRgbAndNames) {
  EXPECT_EQ(ParseCssColor("#fff")->rgb, (Rgb{255, 255, 255}));
  EXPECT_EQ(ParseCssColor(" #4292E0 ")->rgb, (Rgb{0x42, 0x92, 0xe0}));
  EXPECT_NEAR(ParseCssColor("#ff000080")->alpha, 128 / 255.0, 1e-9);
  EXPECT_EQ(ParseCssColor("rgb(10, 20, 30)")->rgb, (Rgb{10, 20, 30}));
  EXPECT_EQ(ParseCssColor("rgb(100%,0%,50%)")->rgb, (Rgb{255, 0, 128}));
  EXPECT_NEAR(ParseCssColor("rgba(1,2,3,0.25)")->alpha, 0.25, 1e-9);
  EXPECT_EQ(ParseCssColor("Red")->rgb, (Rgb{255, 0, 0}));
  EXPECT_EQ(ParseCssColor("rebeccapurple")->rgb, (Rgb{0x66, 0x33, 0x99}));
  EXPECT_EQ(ParseCssColor("aliceblue")->rgb, (Rgb{0xf0, 0xf8, 0xff}));
  EXPECT_EQ(ParseCssColor("yellowgreen")->rgb, (Rgb{0x9a, 0xcd, 0x32}));
  EXPECT_EQ(ParseCssColor("transparent")->alpha, 0.0);
  EXPECT_FALSE(ParseCssColor("none"));
  EXPECT_FALSE(ParseCssColor("currentColor"));
  EXPECT_FALSE(ParseCssColor("url(#g)"));
  EXPECT_FALSE(ParseCssColor("#12345"));
  EXPECT_FALSE(ParseCssColor("notacolor"));
}

TEST(Color, LabOfKnownColours) {
  const Lab white = ToLab(Rgb{255, 255, 255});
  EXPECT_NEAR(white.L, 100.0, 0.5);
  EXPECT_NEAR(white.a, 0.0, 0.5);
  const Lab black = ToLab(Rgb{0, 0, 0});
  EXPECT_NEAR(black.L, 0.0, 0.5);
  const Lab red = ToLab(Rgb{255, 0, 0});
  EXPECT_GT(red.a, 60.0);
  // Round trip through Lab is within one step per channel.
  const Rgb c{66, 146, 224};
  const Rgb back = ToRgb(ToLab(c));
  EXPECT_LE(std::abs(back.r - c.r), 1);
  EXPECT_LE(std::abs(back.g - c.g), 1);
  EXPECT_LE(std::abs(back.b - c.b), 1);
}

TEST(Color, DeltaE2000MatchesSharmaReferencePair) {
  // Pair 1 of Sharma, Wu & Dalal's CIEDE2000 test data: dE00 = 2.0425.
  EXPECT_NEAR(DeltaE2000(Lab{50.0, 2.6772, -79.7751}, Lab{50.0, 0.0, -82.7485}), 2.0425, 1e-3);
  EXPECT_EQ(DeltaE2000(Rgb{1, 2, 3}, Rgb{1, 2, 3}), 0.0);
  EXPECT_GT(DeltaE2000(Rgb{255, 0, 0}, Rgb{0, 0, 255}), 40.0);
}

TEST(Color, BatchLabEqualsSingle) {
  std::vector<Rgb> colors{{0, 0, 0}, {12, 200, 77}, {255, 255, 0}};
  const auto lab = ToLab(colors);
  for (size_t i = 0; i < colors.size(); ++i) {
    EXPECT_DOUBLE_EQ(lab[i].L, ToLab(colors[i]).L);
    EXPECT_DOUBLE_EQ(lab[i].b, ToLab(colors[i]).b);
  }
}

}  // namespace
}  // namespace svg360
