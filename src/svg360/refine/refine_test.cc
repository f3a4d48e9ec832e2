// Golden round trips, as potrace's own check does: vectorize rendered views, render the SVGs
// back with librsvg and compare with the rasters they came from.
#include "svg360/refine/refine.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <pugixml.hpp>

#include "svg360/eval/roundtrip.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {
namespace {

TEST(Refine, SnapsToPaletteWithNearBlackBias) {
  const std::vector<PaletteEntry> palette = {{{200, 40, 40}, 10}, {{30, 30, 34}, 5}, {{250, 250, 250}, 3}};
  RefineOptions options;
  bool snapped = false;
  EXPECT_EQ(AlignToPalette({205, 45, 42}, palette, options, &snapped), (Rgb{200, 40, 40}));
  EXPECT_TRUE(snapped);
  EXPECT_EQ(AlignToPalette({0, 0, 0}, palette, options), (Rgb{30, 30, 34}));  // near black -> darkest
  EXPECT_EQ(AlignToPalette({0, 200, 0}, palette, options, &snapped), (Rgb{0, 200, 0}));  // too far: kept
  EXPECT_FALSE(snapped);
  // A dark colour the designer chose stays itself beside a darker outline colour (the
  // butterfly's #321b41 body beside #212121 antennae).
  const std::vector<PaletteEntry> dark = {{{83, 53, 102}, 10}, {{50, 27, 65}, 4}, {{33, 33, 33}, 1}};
  EXPECT_EQ(AlignToPalette({50, 27, 65}, dark, options), (Rgb{50, 27, 65}));
  EXPECT_EQ(AlignToPalette({10, 10, 10}, dark, options), (Rgb{33, 33, 33}));  // a shaded black still snaps
}

TEST(Refine, DropsMicroPathsAndMergesSameColourLayers) {
  VectorView view;
  view.size = 512;
  PartVector part;
  part.label = 1;
  part.layers.push_back({{10, 10, 10}, {{"M0 0L10 0L10 10Z", 50}, {"M0 0L1 0L1 1Z", 1}}, 50});
  part.layers.push_back({{12, 11, 10}, {{"M0 0L5 0L5 5Z", 12}}, 12});
  view.parts.push_back(part);
  const RefineStats stats = RefineView(view, {{{10, 10, 10}, 1}}, RefineOptions{});
  EXPECT_EQ(stats.removed_subpaths, 1);
  EXPECT_EQ(stats.merged_layers, 1);
  ASSERT_EQ(view.parts[0].layers.size(), 1u);
  EXPECT_EQ(view.parts[0].layers[0].subpaths.size(), 1u);
}

TEST(Refine, RoundTripMatchesTheRenderedViews) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const std::vector<ViewAngle> views = ParseGrid("0/0;45/0;90/0;180/0;30/45;135/45;0/90;0/-45");
  int checked = 0;
  double worst_min = 1, worst_weighted = 1, worst_delta = 0, worst_cracks = 0, worst_ssim = 1;
  for (const auto& path : testing::SharedSvgs("dev")) {
    const std::string name = path.filename().string();
    if (name.find("dolphin") == std::string::npos && name.find("motor-scooter") == std::string::npos &&
        name.find("automobile") == std::string::npos && name.find("birthday-cake") == std::string::npos &&
        name.find("teapot") == std::string::npos)
      continue;
    InputOptions input;
    const Drawing drawing = LoadDrawing(path, input);
    Asset3D asset = InflateDrawing(drawing, InflateOptions{});
    FitFrame(asset, FrameMode::kFit);
    const auto renders = RenderViews(asset, views, RenderOptions{});
    std::map<std::string, Rgb> part_color;
    for (size_t i = 0; i < renders.size(); ++i) {
      VectorView vector = VectorizeView(renders[i], drawing.parts, VectorizeOptions{});
      RefineView(vector, drawing.palette, RefineOptions{});
      const std::string svg = WriteViewSvg(vector, drawing.parts);
      const RoundTrip r = CompareRoundTrip(svg, renders[i], drawing.parts);
      // Per-part IoU: 0.97 area-weighted holds; the thinnest parts (slivers and strips 1-4 px
      // wide, where nearly every pixel is a boundary pixel decided by coverage 0.5) reach only
      // 0.65-0.97 (dolphin's belly seen from behind: 0.75; with the object depth model a band
      // of the birthday cake seen edge-on at yaw 90: 0.665).
      EXPECT_GE(r.weighted_part_iou, 0.97) << name << " view " << i;
      EXPECT_GE(r.min_part_iou, 0.65) << name << " view " << i;
      worst_min = std::min(worst_min, r.min_part_iou);
      worst_weighted = std::min(worst_weighted, r.weighted_part_iou);
      worst_delta = std::max(worst_delta, r.mean_delta_e);
      worst_cracks = std::max(worst_cracks, r.crack_fraction);
      EXPECT_LE(r.mean_delta_e, 1.5) << name << " view " << i;
      EXPECT_LE(r.crack_fraction, 0.001) << name << " view " << i;
      EXPECT_LE(vector.PathCount(), 2 * std::max(1, r.parts)) << name << " view " << i;
      // Explicit attributes, palette colours, one colour per part across views.
      pugi::xml_document doc;
      ASSERT_TRUE(doc.load_string(svg.c_str()));
      for (pugi::xpath_node node : doc.select_nodes("//path")) {
        ASSERT_TRUE(node.node().attribute("fill")) << name;
        ASSERT_TRUE(node.node().attribute("fill-rule")) << name;
      }
      for (const PartVector& p : vector.parts) {
        const Rgb bottom = p.layers[0].color;
        double nearest = 1e9;
        for (const PaletteEntry& e : drawing.palette) nearest = std::min(nearest, DeltaE2000(bottom, e.color));
        EXPECT_LE(nearest, 2.0) << name << " part " << drawing.parts[p.label - 1].id;
        const std::string& id = drawing.parts[p.label - 1].id;
        if (!part_color.count(id)) part_color[id] = bottom;
        EXPECT_EQ(part_color[id], bottom) << name << " part " << id << " changed colour in view " << i;
      }
      if (i == 0) {
        const cv::Mat reference = SvgRenderer(drawing.doc, ViewFrameTransform(drawing.canvas, asset)).RenderDocument();
        const double ssim = Ssim(r.raster, reference);
        EXPECT_GE(ssim, 0.95) << name;
        worst_ssim = std::min(worst_ssim, ssim);
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 5);
  std::printf("round trip over 5 SVGs x 8 views: worst part IoU %.3f, worst area-weighted part IoU %.3f, "
              "worst mean dE00 %.3f, worst crack fraction %.5f, worst front SSIM %.3f\n",
              worst_min, worst_weighted, worst_delta, worst_cracks, worst_ssim);
}

}  // namespace
}  // namespace svg360
