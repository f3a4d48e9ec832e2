#include "svg360/edit/edit.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360 {
namespace {

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path MakeFamily(const std::string& name) {
  const fs::path dir = testing::TempDir(name);
  const fs::path svg = testing::WriteText(dir, "in.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
      <rect id="body" x="1" y="3" width="8" height="5" fill="#cc3333"/>
      <circle id="eye" cx="3" cy="5" r="1" fill="#111111"/>
      <rect id="fin" x="4" y="1" width="2" height="3" fill="#3333cc"/></svg>)SVG");
  RunOptions options;
  options.input.size = 96;
  options.grid = "0/0;45/0;180/0";
  RunPipeline(svg, dir / "out", options);
  return dir / "out";
}

TEST(Edit, RecolourRenameAndRemoveReachEveryView) {
  const fs::path out = MakeFamily("edit_all");
  const auto manifest = nlohmann::json::parse(Read(out / "manifest.json"));
  const EditSummary s = EditFamily(out, {ParsePartEdit("body:fill=#00aa00"), ParsePartEdit("eye:rename=left eye"),
                                         ParsePartEdit("fin:remove")});
  EXPECT_EQ(s.views_changed, 3);
  for (const auto& v : manifest["views"]) {
    const std::string svg = Read(out / v["file"].get<std::string>());
    EXPECT_NE(svg.find("#00aa00"), std::string::npos) << v["file"];
    EXPECT_EQ(svg.find("#cc3333"), std::string::npos) << v["file"];
    EXPECT_EQ(svg.find("part-fin"), std::string::npos) << v["file"];
  }
  EXPECT_NE(Read(out / "views" / "000_yaw000_pitch+00.svg").find("data-name=\"left eye\""), std::string::npos);
  const auto after = nlohmann::json::parse(Read(out / "manifest.json"));
  for (const auto& p : after["parts"]) {
    if (p["id"] == "body") {
      EXPECT_EQ(p["color"], "#00aa00");
    }
    if (p["id"] == "eye") {
      EXPECT_EQ(p["name"], "left eye");
    }
    if (p["id"] == "fin") {
      EXPECT_TRUE(p["removed"].get<bool>());
    }
  }
}

TEST(Edit, BadEditsChangeNothing) {
  const fs::path out = MakeFamily("edit_bad");
  const std::string before = Read(out / "views" / "000_yaw000_pitch+00.svg");
  EXPECT_THROW(EditFamily(out, {ParsePartEdit("body:fill=#00aa00"), ParsePartEdit("nosuch:remove")}), InputError);
  EXPECT_THROW(ParsePartEdit("body:fill=notacolour"), InputError);
  EXPECT_THROW(ParsePartEdit("body:paint=red"), InputError);
  EXPECT_THROW(EditFamily(out.parent_path() / "missing", {ParsePartEdit("body:remove")}), InputError);
  EXPECT_EQ(Read(out / "views" / "000_yaw000_pitch+00.svg"), before);
}

}  // namespace
}  // namespace svg360
