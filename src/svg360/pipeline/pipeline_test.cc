#include "svg360/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <fstream>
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

}  // namespace
}  // namespace svg360
