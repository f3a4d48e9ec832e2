#include "svg360/edit/edit.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>

#include "svg360/color/color.h"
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

// A part drawn with an SVG gradient keeps it through a recolour: its stops move as its colour
// does (the part's colour is its mean, so the darker stop stays darker), its path keeps the url.
TEST(Edit, RecolourMovesAGradientsStops) {
  const fs::path dir = testing::TempDir("edit_gradient");
  const fs::path svg = testing::WriteText(dir, "in.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
      <defs><linearGradient id="g" x1="0" y1="0" x2="0" y2="1"><stop offset="0" stop-color="#ff7e5f"/>
      <stop offset="1" stop-color="#aa2200"/></linearGradient></defs>
      <rect id="body" x="1" y="1" width="8" height="8" fill="url(#g)"/></svg>)SVG");
  RunOptions options;
  options.input.size = 96;
  options.grid = "0/0;30/0";
  RunPipeline(svg, dir / "out", options);
  const fs::path front = dir / "out" / "views" / "000_yaw000_pitch+00.svg";
  ASSERT_NE(Read(front).find("<linearGradient"), std::string::npos);
  EditFamily(dir / "out", {ParsePartEdit("body:fill=#2255cc")});
  const std::string after = Read(front);
  EXPECT_NE(after.find("<linearGradient"), std::string::npos);
  EXPECT_NE(after.find("fill=\"url(#part-body-fill)\""), std::string::npos);
  EXPECT_EQ(after.find("#ff7e5f"), std::string::npos);
  EXPECT_EQ(after.find("#aa2200"), std::string::npos);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(after.c_str()));
  std::vector<Rgb> stops;
  for (const pugi::xpath_node& n : doc.select_nodes("//stop"))
    stops.push_back(ParseCssColor(n.node().attribute("stop-color").value())->rgb);
  ASSERT_EQ(stops.size(), 2u);
  EXPECT_GT(stops[0].b, stops[0].r);  // blue now
  EXPECT_GT(int(stops[0].r) + stops[0].g + stops[0].b, int(stops[1].r) + stops[1].g + stops[1].b);  // still lighter on top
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
  const std::string front = Read(out / "views" / "000_yaw000_pitch+00.svg");
  EXPECT_NE(front.find("data-name=\"left eye\""), std::string::npos);
  EXPECT_NE(front.find("inkscape:label=\"left eye\""), std::string::npos);
  EXPECT_NE(front.find("<title>left eye</title>"), std::string::npos);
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

// A line family (issue 18): a recolour changes the part's stroke in every view and never fills
// a stroked path.
TEST(Edit, RecolouringALinePartChangesItsStroke) {
  const fs::path dir = testing::TempDir("edit_lines");
  const fs::path svg = testing::WriteText(dir, "in.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24"
      fill="none" stroke="#222222" stroke-width="2" stroke-linecap="round" stroke-linejoin="round">
      <circle id="wheel" cx="12" cy="13" r="7"/><path id="steam" d="M8 3c1 1 3 1 4 0"/></svg>)SVG");
  RunOptions options;
  options.input.size = 128;
  options.grid = "0/0;45/0;0/45";
  RunPipeline(svg, dir / "out", options);
  const EditSummary s = EditFamily(dir / "out", {ParsePartEdit("wheel:fill=#00aa00")});
  EXPECT_EQ(s.views_changed, 3);
  const auto manifest = nlohmann::json::parse(Read(dir / "out" / "manifest.json"));
  for (const auto& v : manifest["views"]) {
    const std::string view = Read(dir / "out" / v["file"].get<std::string>());
    EXPECT_NE(view.find("stroke=\"#00aa00\""), std::string::npos) << v["file"];
    EXPECT_EQ(view.find("fill=\"#00aa00\""), std::string::npos) << v["file"];
    EXPECT_NE(view.find("stroke=\"#222222\""), std::string::npos) << "the steam keeps its stroke";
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

// Names come through from the input (issue 17): the manifest, every view's part groups (what
// Inkscape's Objects panel and Illustrator's Layers panel show) and `edit`, which takes a name
// when one part alone has it.
TEST(Edit, PartsKeepTheInputsNamesAndAreEditedByName) {
  const fs::path dir = testing::TempDir("edit_names");
  const fs::path svg = testing::WriteText(dir, "car.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" viewBox="0 0 10 10">
      <rect id="path1" inkscape:label="car body" x="1" y="3" width="8" height="4" fill="#cc3333"/>
      <circle id="path2" cx="3" cy="7" r="1.2" fill="#111111"><title>wheel</title></circle>
      <circle id="path3" cx="7" cy="7" r="1.2" fill="#111112"><title>wheel</title></circle></svg>)SVG");
  RunOptions options;
  options.input.size = 96;
  options.grid = "0/0;45/0";
  RunPipeline(svg, dir / "out", options);
  const fs::path out = dir / "out";
  const auto manifest = nlohmann::json::parse(Read(out / "manifest.json"));
  std::map<std::string, std::string> name_of;
  for (const auto& p : manifest["parts"]) name_of[p["id"].get<std::string>()] = p["name"].get<std::string>();
  EXPECT_EQ(name_of["path1"], "car body");
  EXPECT_EQ(name_of["path2"], "wheel");
  EXPECT_EQ(name_of["path3"], "wheel");
  const std::string front = Read(out / "views" / "000_yaw000_pitch+00.svg");
  EXPECT_NE(front.find(R"(id="part-path1" data-part="path1" data-name="car body" inkscape:label="car body")"), std::string::npos) << front;
  EXPECT_NE(front.find("<title>car body</title>"), std::string::npos);
  EXPECT_NE(front.find("<title>wheel</title>"), std::string::npos);
  // Every SVG that carries the names declares their prefix (a browser refuses an unbound one).
  for (const fs::path& file : {out / "views" / "000_yaw000_pitch+00.svg", out / "turntable.svg"}) {
    const std::string text = Read(file);
    EXPECT_NE(text.find("inkscape:label=\"car body\""), std::string::npos) << file;
    EXPECT_NE(text.find("xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\""), std::string::npos) << file;
  }
  EditFamily(out, {ParsePartEdit("car body:fill=#00aa00")});
  EXPECT_NE(Read(out / "views" / "000_yaw000_pitch+00.svg").find("#00aa00"), std::string::npos);
  try {
    EditFamily(out, {ParsePartEdit("wheel:fill=#ffffff")});
    ADD_FAILURE() << "a name two parts share was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 parts are named 'wheel' (path2, path3)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace svg360
