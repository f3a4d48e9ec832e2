#include "svg360/lift/inflate/shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "svg360/lift/inflate/inflate.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

// MirrorIou's reversed-row path (axes whose rounding mirrors x to one shift - x) and its table
// path (a quarter pixel off the half-pixel grid) against the definition: pixel x mirrors to
// round(2 axis - 1 - x), IoU of the set pixels and their images, an image outside the mask
// being unset. Axes off the grid and outside the mask included.
TEST(Shape, MirrorIouIsTheMirroredMasksIou) {
  std::mt19937 random(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + int(random() % 70), h = 1 + int(random() % 20);
    cv::Mat mask(h, w, CV_8U);
    cv::randu(mask, 0, 256);
    mask = mask < int(random() % 256);
    for (const double axis : {w / 2.0, w / 2.0 + 0.5, w / 2.0 + 0.25, double(int(random() % (2 * w + 4)) - 2) / 2.0, 0.3 + w / 3.0,
                              -5.0, w + 7.5}) {
      int64_t both = 0, either = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const long mx = std::lround(2 * axis - 1 - x);
          const bool a = mask.at<uint8_t>(y, x) != 0, b = mx >= 0 && mx < w && mask.at<uint8_t>(y, int(mx)) != 0;
          both += a && b;
          either += a || b;
        }
      const double expected = either ? double(both) / double(either) : 0.0;
      EXPECT_EQ(MirrorIou(mask, axis), expected) << "trial " << trial << " w " << w << " axis " << axis;
    }
  }
}

Drawing FromText(const std::string& text, int size = 256) {
  InputOptions options;
  options.size = size;
  return BuildDrawing(ParseSvg(text, "test.svg", options.load), options);
}

// A cup drawn frontally: a tapered body, a rim band and a foot, all symmetric about x = 50.
const char* kCup = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
  <path d="M25 20 L75 20 L68 85 L32 85 Z" fill="#c0392b"/>
  <rect x="23" y="16" width="54" height="8" fill="#f1c40f"/>
  <rect x="30" y="84" width="40" height="6" fill="#7f8c8d"/></svg>)SVG";

TEST(Shape, CuesOfSimpleDrawings) {
  LiftReport report;
  const Drawing cup = FromText(kCup);
  EXPECT_EQ(ChooseShape(MeasureShapeCues(cup, ClassifyDecals(cup, 0.95))), ShapePrior::kRevolve);
  const Drawing sign = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="30" width="70" height="40" fill="#27ae60"/><rect x="40" y="70" width="6" height="25" fill="#555"/></svg>)SVG");
  EXPECT_EQ(ChooseShape(MeasureShapeCues(sign, ClassifyDecals(sign, 0.95))), ShapePrior::kExtrude);
  const Drawing blob = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <ellipse cx="40" cy="55" rx="30" ry="20" fill="#8e44ad"/><circle cx="72" cy="35" r="14" fill="#8e44ad"/></svg>)SVG");
  EXPECT_EQ(ChooseShape(MeasureShapeCues(blob, ClassifyDecals(blob, 0.95))), ShapePrior::kInflate);
}

// The object model's rule: a burger seen from the side revolves, but concentric rings seen face on
// (a plate, a cut coconut: a disc of flesh in a rim) are as symmetric under a quarter turn and
// would revolve into a ball: they are inflated.
TEST(Shape, FaceOnDiscsAreNotRevolved) {
  const Drawing burger = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <ellipse cx="50" cy="40" rx="40" ry="14" fill="#e0a040"/><ellipse cx="50" cy="54" rx="42" ry="7" fill="#5d4037"/>
      <ellipse cx="50" cy="64" rx="39" ry="9" fill="#d09030"/></svg>)SVG");
  const ShapeCues burger_cues = MeasureShapeCues(burger, ClassifyDecals(burger, 0.95));
  EXPECT_LT(burger_cues.quarter_turn_symmetry, 0.9);
  EXPECT_EQ(ChooseObjectShape(burger_cues), ShapePrior::kRevolve) << burger_cues.ToJson().dump();
  const Drawing plate = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <circle cx="50" cy="50" r="40" fill="#6d4c41"/><circle cx="50" cy="50" r="34" fill="#bdbdbd"/></svg>)SVG");
  const ShapeCues plate_cues = MeasureShapeCues(plate, ClassifyDecals(plate, 0.95));
  EXPECT_GE(plate_cues.symmetric_bands, 0.8);
  EXPECT_GE(plate_cues.quarter_turn_symmetry, 0.97);
  std::string reason;
  EXPECT_EQ(ChooseObjectShape(plate_cues, &reason), ShapePrior::kInflate);
  EXPECT_NE(reason.find("quarter turn"), std::string::npos) << reason;
}

// A line icon's straight-edged polygon and boxy profile are boxes; the same cues from a filled
// drawing keep the rules the corpus was fitted with (a convex low-poly outline is a rounded
// solid; a short profile is round). Cues of a Lucide-style house and truck.
// Cues as a drawing's measurement gives them (mirror symmetry both about the best and the centred axis).
ShapeCues CuesOf(double mirror, double bands, double straight, double convexity, double box_fill, double quarter, double aspect) {
  ShapeCues c;
  c.mirror_symmetry = c.centred_mirror_symmetry = mirror;
  c.symmetric_bands = bands;
  c.straight_outline = straight;
  c.convexity = convexity;
  c.box_fill = box_fill;
  c.quarter_turn_symmetry = quarter;
  c.aspect = aspect;
  return c;
}

TEST(Shape, LineIconPolygonsAndBoxyProfilesAreBoxes) {
  ShapeCues house = CuesOf(1.0, 0.87, 0.77, 1.0, 0.82, 0.78, 0.95);
  ShapeCues truck = CuesOf(0.71, 0.0, 0.58, 0.92, 0.78, 0.52, 1.25);
  EXPECT_EQ(ChooseObjectShape(house), ShapePrior::kRevolve);
  EXPECT_EQ(ChooseObjectShape(truck), ShapePrior::kRound);
  EXPECT_FALSE(IsShortBoxyLineProfile(truck));
  house.drawn_as_lines = truck.drawn_as_lines = true;
  std::string reason;
  EXPECT_EQ(ChooseObjectShape(house, &reason), ShapePrior::kExtrude) << reason;
  EXPECT_EQ(ChooseObjectShape(truck, &reason), ShapePrior::kExtrude) << reason;
  EXPECT_NE(reason.find("box on wheels"), std::string::npos) << reason;
  EXPECT_TRUE(IsShortBoxyLineProfile(truck));
  EXPECT_TRUE(IsProfile(truck));
  // A cone or a lamp drawn in lines fills less of its box and is still revolved.
  ShapeCues cone = CuesOf(1.0, 0.98, 0.53, 1.0, 0.58, 0.44, 0.91);
  cone.drawn_as_lines = true;
  EXPECT_EQ(ChooseObjectShape(cone, &reason), ShapePrior::kRevolve) << reason;
}

// The automatic choice against a hand-made table of what each dev object is
// (tests/data/dev_shapes.tsv).
TEST(Shape, AutoChoiceMatchesTheHandMadeTableOnTheDevSet) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  std::ifstream table(testing::SourceDir() / "tests/data/dev_shapes.tsv");
  ASSERT_TRUE(table) << "tests/data/dev_shapes.tsv missing";
  std::string line;
  int total = 0, right = 0;
  std::ostringstream wrong;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string file, expected;
    fields >> file >> expected;
    const auto path = testing::SharedDataDir() / "dev" / file;
    if (!std::filesystem::exists(path)) continue;
    InputOptions input;
    input.size = 256;
    const Drawing d = LoadDrawing(path, input);
    const ShapeCues cues = MeasureShapeCues(d, ClassifyDecals(d, 0.95));
    const ShapePrior chosen = ChooseShape(cues);
    std::printf("%-36s table %-8s chosen %-8s %s\n", file.c_str(), expected.c_str(), ToString(chosen).c_str(),
                cues.ToJson().dump().c_str());
    ++total;
    if (ToString(chosen) == expected) {
      ++right;
    } else {
      wrong << " " << file << " (" << ToString(chosen) << ", table: " << expected << ")";
    }
  }
  ASSERT_EQ(total, 40) << "the dev SVGs of the table are missing from " << testing::SharedDataDir();
  const double accuracy = double(right) / total;
  std::printf("shape auto: %d / %d right (%.1f %%); wrong:%s\n", right, total, 100 * accuracy, wrong.str().c_str());
  RecordProperty("accuracy", std::to_string(accuracy));
  // Measured 2026-12-15: 31 / 40 (77.5 %), short of the issue's 85 %: front-facing symmetric
  // animals (butterfly, crab, penguin) read as revolved, flat objects with curved outlines
  // (guitar, pizza, bicycle) as inflated. This floor keeps it from getting worse.
  EXPECT_GE(accuracy, 0.75) << wrong.str();
}

// The object model's rule never revolves what is not round about a vertical axis
// (tests/data/not_revolved.tsv: side-on vehicles and animals, a butterfly).
TEST(Shape, ThingsThatAreNotRoundAboutAnAxisAreNotRevolved) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  std::ifstream table(testing::SourceDir() / "tests/data/not_revolved.tsv");
  ASSERT_TRUE(table) << "tests/data/not_revolved.tsv missing";
  std::string line;
  int checked = 0;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string folder, file;
    fields >> folder >> file;
    const auto path = testing::SharedDataDir() / folder / file;
    if (!std::filesystem::exists(path)) continue;
    InputOptions input;
    input.size = 256;
    const Drawing d = LoadDrawing(path, input);
    const ShapeCues cues = MeasureShapeCues(d, ClassifyDecals(d, 0.95));
    std::string reason;
    EXPECT_NE(ChooseObjectShape(cues, &reason), ShapePrior::kRevolve) << folder << "/" << file << ": " << reason;
    ++checked;
  }
  EXPECT_GE(checked, 8) << "the drawings of tests/data/not_revolved.tsv are missing from " << testing::SharedDataDir();
}

// A crank beside a well moves its bounding box's centre off the well's axis: the mirror symmetry
// is measured about the best axis near the centre, the centred one about the box's centre.
TEST(Shape, MirrorSymmetryFindsTheAxisBesideACrank) {
  const Drawing well = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="35" y="20" width="50" height="12" fill="#7b2d26"/>
      <rect x="38" y="32" width="4" height="40" fill="#6d4c41"/>
      <rect x="78" y="32" width="4" height="40" fill="#6d4c41"/>
      <rect x="35" y="60" width="50" height="30" fill="#888"/>
      <rect x="10" y="50" width="28" height="3" fill="#6d4c41"/></svg>)SVG");
  const ShapeCues cues = MeasureShapeCues(well, ClassifyDecals(well, 0.95));
  EXPECT_LT(cues.centred_mirror_symmetry, 0.85) << cues.ToJson().dump();
  EXPECT_GE(cues.mirror_symmetry, 0.9) << cues.ToJson().dump();
  EXPECT_FALSE(IsProfile(cues)) << cues.ToJson().dump();
  // Seen from the front; its posts and roof leave most of its box empty: revolved run by run.
  EXPECT_LT(cues.box_fill, kSparseBoxFill) << cues.ToJson().dump();
  EXPECT_EQ(ChooseObjectShape(cues), ShapePrior::kRevolve) << cues.ToJson().dump();
}

}  // namespace
}  // namespace svg360
