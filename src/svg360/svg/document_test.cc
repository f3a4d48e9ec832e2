#include "svg360/svg/document.h"

#include <gtest/gtest.h>

#include "svg360/svg/style.h"
#include "svg360/util/error.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseSvg(text, "in.svg", LoadOptions{});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Document, RejectsBadInputsWithClearMessages) {
  EXPECT_EQ(ErrorOf(""), "in.svg: empty file");
  EXPECT_NE(ErrorOf("hello, world").find("in.svg: not valid XML"), std::string::npos);
  EXPECT_NE(ErrorOf("<html><body/></html>").find("not an SVG document (root element is <html>)"), std::string::npos);
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="5")SVG").find("not valid XML"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg"><rect width="5" height="5"/></svg>)SVG").find("has no size"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 0 10"/>)SVG").find("must be positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" width="-5" height="10"/>)SVG").find("must be positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1e12 1"/>)SVG").find("absurd"), std::string::npos);
}

TEST(Document, RefusesHugeAndDeepDocuments) {
  std::string many = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">)SVG";
  for (int i = 0; i < 100000; ++i) many += "<rect width=\"1\" height=\"1\"/>";
  many += "</svg>";
  EXPECT_NE(ErrorOf(many).find("more than 50000 elements"), std::string::npos);

  std::string deep = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">)SVG";
  for (int i = 0; i < 10000; ++i) deep += "<g>";
  deep += "<rect width=\"1\" height=\"1\"/>";
  for (int i = 0; i < 10000; ++i) deep += "</g>";
  deep += "</svg>";
  EXPECT_NE(ErrorOf(deep).find("nested deeper than 256"), std::string::npos);
}

TEST(Document, RefusesUseCyclesAndBillionLaughs) {
  EXPECT_NE(ErrorOf(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 10 10">
      <g id="a"><use xlink:href="#b"/></g><g id="b"><use href="#a"/></g></svg>)SVG")
                .find("reference cycle"),
            std::string::npos);
  // Ten levels of ten-fold <use>: 10^10 elements once expanded.
  std::string laughs = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><defs><rect id="l0" width="1" height="1"/>)SVG";
  for (int level = 1; level <= 10; ++level) {
    laughs += "<g id=\"l" + std::to_string(level) + "\">";
    for (int k = 0; k < 10; ++k) laughs += "<use href=\"#l" + std::to_string(level - 1) + "\"/>";
    laughs += "</g>";
  }
  laughs += "</defs><use href=\"#l10\"/></svg>";
  EXPECT_NE(ErrorOf(laughs).find("expand to more than"), std::string::npos);
}

TEST(Document, SanitizesScriptsEventsAndExternalReferences) {
  const Document doc = ParseSvg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 10 10" onload="alert(1)">
      <script>alert(2)</script>
      <foreignObject><div/></foreignObject>
      <image xlink:href="http://example.com/a.png" width="5" height="5"/>
      <image href="file:///etc/passwd" width="5" height="5"/>
      <rect width="5" height="5" onclick="x()" fill="url(https://evil/#g)"/>
      <use href="#r"/>
      <rect id="r" width="2" height="2"/></svg>)SVG",
                                "in.svg", LoadOptions{});
  const std::string text = doc.Serialize();
  EXPECT_EQ(text.find("script"), std::string::npos);
  EXPECT_EQ(text.find("alert"), std::string::npos);
  EXPECT_EQ(text.find("foreignObject"), std::string::npos);
  EXPECT_EQ(text.find("example.com"), std::string::npos);
  EXPECT_EQ(text.find("evil"), std::string::npos);
  EXPECT_EQ(text.find("file:"), std::string::npos);
  EXPECT_EQ(text.find("onclick"), std::string::npos);
  EXPECT_NE(text.find("href=\"#r\""), std::string::npos);  // same-document references stay
  EXPECT_GE(doc.warnings.size(), 6u);
}

TEST(Document, StableIdsKeepAuthorsAndNumberTheRest) {
  const Document doc = ParseSvg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
      <rect width="1" height="1"/><circle id="eye" r="1"/><g><path d="M0 0h1v1z"/><rect id="dup" width="1" height="1"/></g>
      <rect id="dup" width="1" height="1"/><defs><rect id="inside-defs" width="1" height="1"/></defs></svg>)SVG",
                                "in.svg", LoadOptions{});
  const auto drawables = doc.Drawables(PartMode::kElements);
  ASSERT_EQ(drawables.size(), 5u);
  EXPECT_EQ(std::string(drawables[0].node.attribute("id").value()), "p001");
  EXPECT_EQ(std::string(drawables[1].node.attribute("id").value()), "eye");
  EXPECT_EQ(std::string(drawables[2].node.attribute("id").value()), "p002");
  // A duplicated author id is not unique, so both copies get fresh ids.
  EXPECT_EQ(std::string(drawables[3].node.attribute("id").value()), "p003");
  EXPECT_EQ(std::string(drawables[4].node.attribute("id").value()), "p004");
  const auto groups = doc.Drawables(PartMode::kGroups);
  ASSERT_EQ(groups.size(), 4u);  // rect, circle, the <g>, rect
  EXPECT_EQ(groups[2].tag, "g");
  EXPECT_FALSE(std::string(groups[2].node.attribute("id").value()).empty());
}

// Parts are named as the designer's tool shows them (issue 17): inkscape:label, a <title> child,
// aria-label, data-name, an author's id that is not an editor serial, the nearest labelled
// group, else the id.
TEST(Document, PartsAreNamedAsTheDesignersToolShowsThem) {
  const Document doc = ParseSvg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" viewBox="0 0 10 10">
      <rect id="path12" inkscape:label="  rear
        wheel " aria-label="not this" width="1" height="1"/>
      <circle id="c" r="1"><title>left eye</title></circle>
      <rect id="r" aria-label="door" data-name="not this" width="1" height="1"/>
      <rect id="Hub_x5F_cap" data-name="hub cap" width="1" height="1"/>
      <rect id="front_bumper" width="1" height="1"/>
      <g inkscape:label="Chassis"><path id="path99" d="M0 0h1v1z"/><rect id="roof" width="1" height="1"/></g>
      <g data-name="Layer 1"><rect width="1" height="1"/></g>
      <rect id="rect7" width="1" height="1"/></svg>)SVG",
                                "in.svg", LoadOptions{});
  const auto drawables = doc.Drawables(PartMode::kElements);
  std::vector<std::string> names;
  for (const DrawableElement& d : drawables) {
    names.push_back(d.name);
    EXPECT_EQ(doc.PartName(d.id), d.name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"rear wheel", "left eye", "door", "hub cap", "front_bumper", "Chassis", "roof",
                                             "Layer 1", "rect7"}));
  // A group drawn as one part (--parts groups) is named by its own label.
  const auto groups = doc.Drawables(PartMode::kGroups);
  EXPECT_TRUE(std::any_of(groups.begin(), groups.end(), [](const DrawableElement& g) { return g.name == "Chassis"; }));
}

TEST(Style, ResolvesStyleInheritanceCurrentColorAndGradients) {
  const Document doc = ParseSvg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
      <defs><linearGradient id="base"><stop offset="0" stop-color="#ff0000"/><stop offset="1" style="stop-color:#0000ff;stop-opacity:.5"/></linearGradient>
      <linearGradient id="g" href="#base"/></defs>
      <g fill="#00ff00" color="#123456" opacity="0.5">
        <rect id="a" width="1" height="1"/>
        <rect id="b" width="1" height="1" fill="currentColor"/>
        <rect id="c" width="1" height="1" style="fill: #abcdef; fill-opacity: 0.5" fill="#000"/>
        <g fill="inherit" opacity="0.5"><rect id="d" width="1" height="1"/></g>
        <rect id="e" width="1" height="1" fill="url(#g)"/>
        <rect id="f" width="1" height="1" fill="none" stroke="red" stroke-width="2"/>
      </g>
      <rect id="r" fill="#111111" width="1" height="1"/><use id="u" href="#r"/></svg>)SVG",
                                "in.svg", LoadOptions{});
  auto style = [&](const char* id) { return ResolveStyle(doc, doc.FindById(id)); };
  EXPECT_EQ(style("a").fill.color, (Rgb{0, 255, 0}));
  EXPECT_DOUBLE_EQ(style("a").opacity, 0.5);
  EXPECT_EQ(style("b").fill.color, (Rgb{0x12, 0x34, 0x56}));
  EXPECT_EQ(style("c").fill.color, (Rgb{0xab, 0xcd, 0xef}));  // style attribute beats the attribute
  EXPECT_DOUBLE_EQ(style("c").fill_opacity, 0.5);
  EXPECT_EQ(style("d").fill.color, (Rgb{0, 255, 0}));
  EXPECT_DOUBLE_EQ(style("d").opacity, 0.25);
  const ComputedStyle e = style("e");
  ASSERT_EQ(e.fill.kind, Paint::Kind::kGradient);
  ASSERT_EQ(e.fill.stops.size(), 2u);  // through the href chain
  EXPECT_EQ(e.fill.stops[1], (Rgb{0, 0, 255}));
  EXPECT_DOUBLE_EQ(e.fill.stop_alpha[1], 0.5);
  EXPECT_EQ(style("f").fill.kind, Paint::Kind::kNone);
  EXPECT_EQ(style("f").stroke.color, (Rgb{255, 0, 0}));
  EXPECT_DOUBLE_EQ(style("f").stroke_width, 2.0);
  EXPECT_EQ(style("u").fill.color, (Rgb{0x11, 0x11, 0x11}));
}

// What the line path asks of properties ResolveStyle does not model: the style attribute wins
// over the presentation attribute, the last declaration in it wins, "!important" and case go.
TEST(Style, DeclaredPropertyReadsTheStyleAttributeFirst) {
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_string(R"svg(<path stroke-dasharray="4 2" style="Stroke-Dasharray: 1 1 ; stroke-dasharray:none !important" clip-path="url(#c)"/>)svg"));
  const pugi::xml_node path = doc.first_child();
  EXPECT_EQ(DeclaredProperty(path, "stroke-dasharray"), "none");
  EXPECT_EQ(DeclaredProperty(path, "clip-path"), "url(#c)");
  EXPECT_EQ(DeclaredProperty(path, "filter"), "");
}

}  // namespace
}  // namespace svg360
