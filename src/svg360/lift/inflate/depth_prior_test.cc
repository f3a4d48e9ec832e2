#include "svg360/lift/inflate/depth_prior.h"

#include <gtest/gtest.h>

#include <cmath>

#include "svg360/svg/document.h"

namespace svg360 {
namespace {

using Words = std::vector<std::string>;

TEST(DepthPrior, NamesSplitIntoTheTablesWords) {
  EXPECT_EQ(NameWords("TrafficLight_2"), (Words{"traffic", "light"}));
  EXPECT_EQ(NameWords("Shield_Celtic_Golden"), (Words{"shield", "celtic", "golden"}));
  EXPECT_EQ(NameWords("fish1"), (Words{"fish"}));
  EXPECT_EQ(NameWords("traffic-lights.svg"), (Words{"traffic", "light", "svg"}));
  EXPECT_EQ(NameWords("Rocks and grass"), (Words{"rock", "and", "grass"}));  // -ss stays
  EXPECT_EQ(NameWords("bus"), (Words{"bus"}));                               // 3 letters: no plural
  EXPECT_EQ(NameWords("Cactus_Axis"), (Words{"cactus", "axis"}));             // -us, -is: no plural
  EXPECT_EQ(NameWords("1f42c"), Words{});                                    // an emoji code point says nothing
  EXPECT_EQ(NameWords("a b 42 \xc3\xa9t\xc3\xa9"), Words{});                  // short words, numbers, non-ASCII split
}

TEST(DepthPrior, TheNameIsTheTitleThenTheAriaLabelThenTheFileStem) {
  const LoadOptions load;
  EXPECT_EQ(DrawingName(ParseSvg(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1" aria-label="x"><title>  Stop
      sign </title><rect width="1" height="1"/></svg>)", "dir/icon-7.svg", load)),
            "Stop sign");
  EXPECT_EQ(DrawingName(ParseSvg(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1" aria-label="Traffic light"><rect width="1" height="1"/></svg>)",
                                 "dir/icon-7.svg", load)),
            "Traffic light");
  EXPECT_EQ(DrawingName(ParseSvg(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"><rect width="1" height="1"/></svg>)", "dir/icon-7.svg", load)),
            "icon-7");
}

TEST(DepthPrior, KnownWordsGiveTheirMeanAndOthersNothing) {
  const DepthPrior unknown = LookUpDepthPrior("1f42c");
  EXPECT_TRUE(unknown.words.empty());
  EXPECT_DOUBLE_EQ(unknown.factor, 1);
  // Signs are thin plates (the rules make them as deep as a box), bushes rounder than a profile's
  // inflation: the fitted table says so.
  const DepthPrior sign = LookUpDepthPrior("Sign_Stop"), bush = LookUpDepthPrior("Bush3");
  ASSERT_EQ(sign.words, Words{"sign"});
  ASSERT_EQ(bush.words, Words{"bush"});
  EXPECT_LT(sign.factor, 0.8);
  EXPECT_GT(bush.factor, sign.factor);
  // A name of two known words takes the geometric mean of their factors.
  const DepthPrior both = LookUpDepthPrior("Sign_Bush");
  EXPECT_EQ(both.words, (Words{"sign", "bush"}));
  EXPECT_NEAR(both.factor, std::sqrt(sign.factor * bush.factor), 1e-9);
  for (const DepthPrior& p : {unknown, sign, bush, both}) {
    EXPECT_GE(p.factor, kDepthPriorRange[0]);
    EXPECT_LE(p.factor, kDepthPriorRange[1]);
  }
}

}  // namespace
}  // namespace svg360
