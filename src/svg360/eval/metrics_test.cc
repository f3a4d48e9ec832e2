#include "svg360/eval/metrics.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "svg360/color/color.h"
#include "svg360/eval/roundtrip.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

TEST(Metrics, AdjacentViewsOfTheDefaultGridShape) {
  // A 4-view ring at pitch 0 plus one view above yaw 0.
  const auto pairs = AdjacentViews({{0, 0}, {90, 0}, {180, 0}, {270, 0}, {0, 45}});
  // Ring: 4 pairs with wrap-around; column at yaw 0: (0,0)-(0,45).
  EXPECT_EQ(pairs.size(), 5u);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(3, 0)), pairs.end());
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::make_pair(0, 4)), pairs.end());
}

TEST(Metrics, MeanDeltaEIsZeroForIdenticalImagesAndPositiveOtherwise) {
  cv::Mat a(8, 8, CV_8UC4, cv::Scalar(200, 30, 30, 255)), b = a.clone();
  const cv::Mat mask = AlphaMask(a);
  EXPECT_EQ(MeanDeltaE(a, b, mask), 0.0);
  b.setTo(cv::Scalar(30, 30, 200, 255));
  EXPECT_GT(MeanDeltaE(a, b, mask), 30.0);
}

// A hand-made family of three views on one ring (yaw 0, 120, 240: three adjacent pairs), each
// view one part "p001" drawn as a square of `colors[i]`, plus optional extra squares.
std::filesystem::path WriteFamily(const std::string& name, const std::vector<std::string>& colors,
                                  const std::vector<std::string>& extra = {"", "", ""}) {
  const auto dir = testing::TempDir(name);
  std::filesystem::create_directories(dir / "views");
  nlohmann::json views = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    const std::string file = "views/" + std::to_string(i) + ".svg";
    std::string svg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="64" height="64" viewBox="0 0 64 64">)"
                      R"(<g data-part="p001"><path fill=")" + colors[i] + R"(" d="M8 8h48v48h-48z"/></g>)";
    if (!extra[i].empty()) svg += R"(<g data-part="p002"><path fill=")" + extra[i] + R"(" d="M20 20h10v10h-10z"/></g>)";
    svg += "</svg>";
    std::ofstream(dir / file) << svg;
    views.push_back({{"index", i}, {"yaw", 120.0 * i}, {"pitch", 0.0}, {"file", file}});
  }
  const nlohmann::json manifest = {{"size", 64}, {"parts", {{{"id", "p001"}, {"color", colors[0]}}}}, {"views", views}};
  std::ofstream(dir / "manifest.json") << manifest.dump();
  return dir;
}

double Mean(const nlohmann::json& summary) { return summary["mean"].get<double>(); }

TEST(Metrics, IdenticalViewsHaveNoDrift) {
  const nlohmann::json m = EvaluateFamily(WriteFamily("family_same", {"#c0392b", "#c0392b", "#c0392b"}));
  EXPECT_EQ(m["adjacent_pairs"], 3);
  EXPECT_DOUBLE_EQ(m["rmse_path"]["spread_around_family_mean"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(Mean(m["delta_n_color_nbr"]), 0.0);
  EXPECT_DOUBLE_EQ(Mean(m["delta_e2000_palette_drift_nbr"]), 0.0);
  EXPECT_DOUBLE_EQ(Mean(m["delta_e2000_part_vs_input"]), 0.0);
  EXPECT_DOUBLE_EQ(Mean(m["continuity"]["silhouette_iou_nbr"]), 1.0);
  EXPECT_NEAR(Mean(m["continuity"]["ssim_nbr"]), 1.0, 1e-9);
}

TEST(Metrics, OneExtraColourInOneViewGivesTwoOverThePairs) {
  // View 1 has one more colour: it differs from both its neighbours, so |dN| = 1 on 2 of 3 pairs.
  const nlohmann::json m =
      EvaluateFamily(WriteFamily("family_extra", {"#c0392b", "#c0392b", "#c0392b"}, {"", "#2980b9", ""}));
  EXPECT_NEAR(Mean(m["delta_n_color_nbr"]), 2.0 / 3.0, 1e-12);
  // Path counts 1, 2, 1: the spread around the mean 4/3 is sqrt(2/9).
  EXPECT_NEAR(m["rmse_path"]["spread_around_family_mean"].get<double>(), std::sqrt(2.0 / 9.0), 1e-12);
}

TEST(Metrics, AKnownColourShiftGivesItsCiede2000) {
  // View 1's colour moves by a known CIEDE2000 (our DeltaE2000, itself checked against Sharma's
  // published pairs in color_test): it shows in the two pairs with view 1 and in one of the three
  // part-vs-input comparisons.
  const Rgb a{192, 57, 43}, b{170, 80, 60};
  const double delta = DeltaE2000(a, b);
  ASSERT_GT(delta, 5);
  const nlohmann::json m = EvaluateFamily(WriteFamily("family_shift", {ToHex(a), ToHex(b), ToHex(a)}));
  EXPECT_NEAR(Mean(m["delta_e2000_palette_drift_nbr"]), 2.0 * delta / 3.0, 1e-9);
  EXPECT_NEAR(Mean(m["delta_e2000_part_vs_input"]), delta / 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(Mean(m["delta_n_color_nbr"]), 0.0);
}

}  // namespace
}  // namespace svg360
