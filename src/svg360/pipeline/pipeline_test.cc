#include "svg360/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include "svg360/util/error.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360 {
namespace {

TEST(Pipeline, WritesOutputAndOptions) {
  const fs::path dir = testing::TempDir("pipeline");
  const fs::path svg = testing::WriteText(
      dir, "two.svg",
      R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="10" height="5" fill="red"/><circle cx="5" cy="5" r="3" fill="blue"/></svg>)SVG");
  RunOptions options;
  options.input.size = 64;
  const RunSummary summary = RunPipeline(svg, dir / "out", options);
  EXPECT_EQ(summary.parts, 2);
  ASSERT_TRUE(fs::exists(dir / "out" / "options.json"));
  std::ifstream in(dir / "out" / "options.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["input"]["size"], 64);
  EXPECT_TRUE(fs::exists(dir / "out" / "parts.json"));
}

TEST(Pipeline, BadInputLeavesNoOutput) {
  const fs::path dir = testing::TempDir("pipeline_bad");
  const fs::path svg = testing::WriteText(dir, "bad.svg", "<svg");
  RunOptions options;
  EXPECT_THROW(RunPipeline(svg, dir / "out", options), InputError);
  EXPECT_FALSE(fs::exists(dir / "out"));
  // No temporary folder left beside it either.
  for (const auto& entry : fs::directory_iterator(dir)) EXPECT_EQ(entry.path().filename(), "bad.svg");
}

// Every --segmentation mode runs the whole pipeline: views fully covered by parts, the
// propagation recorded in the manifest, every part of a view in the part table, and the same
// bytes twice.
TEST(Pipeline, EverySegmentationModeWritesAConsistentFamily) {
  const fs::path dir = testing::TempDir("pipeline_segment");
  const fs::path svg = testing::SourceDir() / "examples/dolphin.svg";
  for (const std::string mode : {"labels", "spatial", "tracking", "auto", "none"}) {
    RunOptions options;
    options.input.size = 128;
    options.grid = "yaw=0:360:30,pitch=0";
    options.segment.mode = ParseSegmentationMode(mode);
    const fs::path out = dir / mode;
    const RunSummary summary = RunPipeline(svg, out, options);
    EXPECT_EQ(summary.views, 12) << mode;
    std::ifstream in(out / "manifest.json");
    const auto manifest = nlohmann::json::parse(in);
    std::set<std::string> ids;
    for (const auto& p : manifest["parts"]) ids.insert(p["id"].get<std::string>());
    for (const auto& v : manifest["views"]) {
      EXPECT_GT(v["paths"].get<int>(), 0) << mode;
      for (const auto& id : v["parts_visible"]) EXPECT_TRUE(ids.count(id.get<std::string>())) << mode << " " << id;
    }
    if (mode == "labels") {
      EXPECT_FALSE(manifest.contains("segmentation"));
      continue;
    }
    ASSERT_TRUE(manifest.contains("segmentation")) << mode;
    const auto& seg = manifest["segmentation"];
    EXPECT_EQ(seg["mode"], mode);
    EXPECT_EQ(seg["schedule"].size(), 12u);
    EXPECT_EQ(seg["schedule"][0], 0);
    if (mode == "none") {
      EXPECT_EQ(manifest["parts"].size(), 1u);
    } else {
      EXPECT_EQ(manifest["parts"][0]["id"], "p001");  // the input's ids come first, unchanged
    }
    if (mode == "spatial") {
      EXPECT_GE(seg["against_asset_labels"]["label_consistency"].get<double>(), 0.9);
      EXPECT_EQ(seg["read"], "geometric");
    }
  }
  // Same input, same options: same bytes.
  RunOptions options;
  options.input.size = 128;
  options.grid = "yaw=0:360:30,pitch=0";
  options.segment.mode = SegmentationMode::kSpatial;
  RunPipeline(svg, dir / "again", options);
  for (const auto& entry : fs::directory_iterator(dir / "spatial" / "views")) {
    std::ifstream a(entry.path()), b(dir / "again" / "views" / entry.path().filename());
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(sa, sb) << entry.path().filename();
  }
}

}  // namespace
}  // namespace svg360
