#include "svg360/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "svg360/eval/metrics.h"
#include "svg360/eval/novel_views.h"
#include "svg360/eval/roundtrip.h"
#include "svg360/pipeline/sprites.h"
#include "svg360/pipeline/view_canvas.h"
#include "svg360/util/output_dir.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"
#include "svg360/vectorize/view_svg.h"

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

// options.json is what ran: the choices the stages resolved are written in. A views folder sets
// the grid and the raster size and carries no part ids (labels -> spatial, read on its depth);
// a PLY of our own is splatted with the antialiased filter (--splat-filter auto).
TEST(Pipeline, OptionsJsonRecordsWhatRan) {
  const fs::path dir = testing::TempDir("pipeline_options_ran");
  const fs::path input = testing::SourceDir() / "examples" / "dolphin.svg";
  RunOptions exporting;
  exporting.input.size = 64;
  exporting.grid = "0/0;90/0;45/30";
  exporting.output.export_views = dir / "views";
  exporting.output.export_gaussians = dir / "dolphin.ply";
  exporting.output.export_gaussians_count = 20000;
  RunPipeline(input, dir / "exported", exporting);
  const auto read_options = [&](const fs::path& out) {
    std::ifstream in(out / "options.json");
    return nlohmann::json::parse(in);
  };
  const nlohmann::json asked = read_options(dir / "exported");
  EXPECT_EQ(asked["segment"]["mode"], "labels");
  EXPECT_EQ(asked["render"]["splat_filter"], "auto");  // a mesh is not splatted

  RunOptions from_views;
  from_views.input.size = 96;  // the folder's views set the size
  from_views.lifter = "views:" + (dir / "views").string();
  RunPipeline(input, dir / "from_views", from_views);
  const nlohmann::json views_ran = read_options(dir / "from_views");
  EXPECT_EQ(views_ran["segment"]["mode"], "spatial");
  EXPECT_EQ(views_ran["segment"]["read"], "geometric");
  std::ifstream exported_manifest(dir / "exported" / "manifest.json");
  EXPECT_EQ(views_ran["input"]["size"], nlohmann::json::parse(exported_manifest)["size"]);  // the views' side
  EXPECT_EQ(ParseGrid(views_ran["grid"].get<std::string>()).size(), 3u);
  EXPECT_EQ(views_ran["grid"], GridSpec(ParseGrid("0/0;90/0;45/30")));

  RunOptions from_ply;
  from_ply.input.size = 64;
  from_ply.grid = "0/0;90/0";
  from_ply.lifter = "ply:" + (dir / "dolphin.ply").string();
  RunPipeline(input, dir / "from_ply", from_ply);
  const nlohmann::json ply_ran = read_options(dir / "from_ply");
  EXPECT_EQ(ply_ran["render"]["splat_filter"], "antialiased");
  EXPECT_EQ(ply_ran["segment"]["mode"], "labels");  // our PLY carries its parts
}

// Determinism: the same input and options write the same bytes, whatever the thread count, with
// propagated part ids too (whose manifest block once carried the stage's wall time). options.json
// records the thread count and is left out.
TEST(Pipeline, SameInputAndOptionsWriteTheSameBytes) {
  const fs::path dir = testing::TempDir("pipeline_same_bytes");
  RunOptions options;
  options.input.size = 128;
  options.grid = "yaw=0:359:60,pitch=-30:30:30";
  options.segment.mode = SegmentationMode::kSpatial;
  options.segmentation_chosen = true;
  const fs::path input = testing::SourceDir() / "examples" / "dolphin.svg";
  options.threads = 1;
  RunPipeline(input, dir / "one", options);
  options.threads = 2;
  RunPipeline(input, dir / "two", options);
  int compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "one")) {
    if (!entry.is_regular_file() || entry.path().filename() == "options.json") continue;
    const fs::path other = dir / "two" / fs::relative(entry.path(), dir / "one");
    SCOPED_TRACE(other.string());
    ASSERT_TRUE(fs::exists(other));
    EXPECT_EQ(ReadFileLimited(entry.path(), 1 << 28), ReadFileLimited(other, 1 << 28));
    ++compared;
  }
  EXPECT_GT(compared, 18);  // 18 view SVGs, the manifest, the viewer, the sheets
}

// Issue 17 §1: with default options view 0 is the input on its own canvas. Its SVG, given the
// input's viewBox (as when pasted into the input's document at the origin), renders as the
// input (alpha IoU >= 0.99, mean CIEDE2000 <= 1 over the input's foreground, gradients
// included), and the canvas grew enough that no view of the default grid has foreground on its
// outermost pixels.
// Issue 20: a streamed run hands every view on once, with its full render, then drops the
// render's images; what it traces is exactly what a run that keeps every render traces.
TEST(Pipeline, ViewsAreStreamedOnceThenDropped) {
  const fs::path dir = testing::TempDir("pipeline-stream");
  const fs::path svg = testing::WriteText(
      dir, "two.svg",
      R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><rect width="10" height="5" fill="red"/><circle cx="5" cy="5" r="3" fill="blue"/></svg>)SVG");
  RunOptions options;
  options.input.size = 96;
  options.grid = "yaw=0:360:45,pitch=0";
  const StageResults kept = RunStages(svg, options);
  std::mutex mutex;
  std::vector<int> calls(kept.views.size(), 0);
  ViewStream stream;
  stream.keep_renders = false;
  stream.on_view = [&](size_t i, const StageResults& r) {
    const std::lock_guard<std::mutex> lock(mutex);
    ++calls[i];
    // While the view is handed on, its render is whole and matches the kept run's.
    EXPECT_EQ(r.renders[i].rgba.size(), kept.renders[i].rgba.size());
    EXPECT_EQ(cv::norm(r.renders[i].rgba, kept.renders[i].rgba, cv::NORM_INF), 0) << "view " << i;
  };
  const StageResults streamed = RunStages(svg, options, stream);
  ASSERT_EQ(streamed.views.size(), 8u);
  for (size_t i = 0; i < streamed.views.size(); ++i) {
    EXPECT_EQ(calls[i], 1) << "view " << i;
    EXPECT_TRUE(streamed.renders[i].rgba.empty()) << "view " << i << " kept its image";
    EXPECT_TRUE(streamed.renders[i].depth.empty());
    EXPECT_EQ(streamed.thumbnails[i].cols, ContactThumbPx(streamed.views.size()));
    EXPECT_EQ(WriteViewSvg(streamed.vectors[i], streamed.parts), WriteViewSvg(kept.vectors[i], kept.parts)) << "view " << i;
  }
}

TEST(Pipeline, ViewZeroIsTheInputOnItsOwnCanvas) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  std::vector<fs::path> inputs;
  for (const auto& entry : fs::directory_iterator(testing::SharedDataDir() / "dev")) {
    if (entry.path().extension() == ".svg") inputs.push_back(entry.path());
  }
  std::sort(inputs.begin(), inputs.end());
  ASSERT_EQ(inputs.size(), 40u);
  RunOptions options;
  int grown = 0, smallest = 1 << 30, largest = 0;
  for (const fs::path& input : inputs) {
    SCOPED_TRACE(input.filename().string());
    const StageResults r = RunStages(input, options);
    const Document& doc = r.drawing.doc;
    grown += r.asset.view_size > r.asset.size;
    smallest = std::min(smallest, r.asset.view_size);
    largest = std::max(largest, r.asset.view_size);

    // View 0's SVG over the input's viewBox.
    pugi::xml_document view0;
    ASSERT_TRUE(view0.load_string(WriteViewSvg(r.vectors[0], r.parts).c_str()));
    const std::string box = std::to_string(doc.view_x) + " " + std::to_string(doc.view_y) + " " +
                            std::to_string(doc.view_width) + " " + std::to_string(doc.view_height);
    view0.document_element().attribute("viewBox").set_value(box.c_str());
    std::ostringstream text;
    view0.save(text);
    const cv::Mat pasted =
        SvgRenderer(ParseSvg(text.str(), "view0.svg", options.input.load), r.drawing.size()).RenderDocument();
    const cv::Mat input_mask = AlphaMask(r.drawing.raster);
    EXPECT_GE(MaskIou(input_mask, AlphaMask(pasted)), 0.99);
    EXPECT_LE(MeanDeltaE(r.drawing.raster, pasted, input_mask), 1.0);

    for (const ViewRender& view : r.renders) {
      cv::Mat alpha;
      cv::extractChannel(view.rgba, alpha, 3);
      const int n = alpha.cols - 1;
      const int border = cv::countNonZero(alpha.row(0)) + cv::countNonZero(alpha.row(n)) +
                         cv::countNonZero(alpha.col(0)) + cv::countNonZero(alpha.col(n));
      EXPECT_EQ(border, 0) << "view " << view.view.yaw << "/" << view.view.pitch << " is clipped";
    }
  }
  // Most lifted icons are deeper or wider somewhere than their drawing.
  EXPECT_GE(grown, 20);
  std::cout << grown << " of " << inputs.size() << " canvases grew; views " << smallest << " to " << largest
            << " px for a " << options.input.size << " px input canvas\n";
}

// Issue 17 §4: --export-sprites packs the pitch-0 ring into an atlas whose TexturePacker JSON
// hash locates every view exactly: the atlas pixels at `frame` are the view's raster at
// `spriteSourceSize`, the raster is transparent outside that box, and no two frames overlap.
// Issue 40 §3: a see-through decal (a veil at 0.45 over a face and a body) is drawn over the
// parts under it, which are traced whole beneath it: in every view where the veil shows, the
// parts under it (their groups alone) cover what the veil covers, and view 0 matches the input.
TEST(Pipeline, PartsUnderASeeThroughDecalAreTracedWholeBeneathIt) {
  const fs::path dir = testing::TempDir("see-through");
  const fs::path svg = testing::WriteText(dir, "veil.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 64 64">
    <rect x="4" y="4" width="56" height="56" rx="8" fill="#3b7dd8"/>
    <circle cx="32" cy="30" r="10" fill="#e0a370"/>
    <path d="M4 30h56v30H4z" fill="#ffffff" opacity=".45"/></svg>)SVG");
  RunOptions options;
  options.input.size = 128;
  options.grid = "yaw=0:360:45,pitch=0";
  const StageResults r = RunStages(svg, options);
  ASSERT_EQ(r.parts.size(), 3u);
  EXPECT_LT(r.parts[2].opacity, 0.5);
  int views_with_veil = 0;
  for (size_t i = 0; i < r.vectors.size(); ++i) {
    const VectorView& view = r.vectors[i];
    VectorView veil = view, beneath = view;
    std::erase_if(veil.parts, [](const PartVector& p) { return p.label != 3; });
    std::erase_if(beneath.parts, [](const PartVector& p) { return p.label == 3; });
    if (veil.parts.empty()) continue;
    ++views_with_veil;
    const auto alpha = [&](const VectorView& v) {
      const cv::Mat rgba = SvgRenderer(ParseSvg(WriteViewSvg(v, r.parts), "view.svg", LoadOptions{}), view.size).RenderDocument();
      cv::Mat a;
      cv::extractChannel(rgba, a, 3);
      return a;
    };
    const cv::Mat veil_mask = alpha(veil) >= 64, under = alpha(beneath) >= 128;
    const int veil_pixels = cv::countNonZero(veil_mask), covered = cv::countNonZero(veil_mask & under);
    EXPECT_GE(covered, 0.98 * veil_pixels) << "view " << i << ": the veil lies over nothing on " << veil_pixels - covered << " px";
  }
  EXPECT_GE(views_with_veil, 5);
  const fs::path out = dir / "family";
  RunPipeline(svg, out, options);
  const nlohmann::json front = EvaluateFamily(out)["front"];
  EXPECT_GE(front["alpha_iou"].get<double>(), 0.98);
  EXPECT_LE(front["mean_delta_e2000_foreground"].get<double>(), 1.0);
}

// Issue 40 §1: a glass at opacity 0.5 with opaque parts inside it. Its texels show their own
// parts' opacity (the beer is opaque, the glass half), the glass is traced although it is only
// half opaque over the background, and what lies on it stays on it in every view.
TEST(Pipeline, ASeeThroughBodyKeepsItsOpaquePartsOnIt) {
  const fs::path dir = testing::TempDir("glass");
  const fs::path svg = testing::WriteText(dir, "glass.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 64 64">
    <path d="M12 8h32v44a6 6 0 0 1-6 6H18a6 6 0 0 1-6-6z" fill="#ffffff" opacity=".5"/>
    <path d="M15 20h26v30a4 4 0 0 1-4 4H19a4 4 0 0 1-4-4z" fill="#f2a71b"/></svg>)SVG");
  RunOptions options;
  options.input.size = 128;
  options.grid = "yaw=0:360:45,pitch=0";
  const StageResults r = RunStages(svg, options);
  ASSERT_EQ(r.parts.size(), 2u);
  const cv::Mat& front = r.renders[0].rgba;
  const int px = front.cols / 2;  // the view's centre: the beer
  EXPECT_EQ(front.at<cv::Vec4b>(int(front.rows * 0.62), px)[3], 255);
  EXPECT_NEAR(front.at<cv::Vec4b>(int(front.rows * 0.2), px)[3], 128, 3);  // the empty top of the glass
  for (size_t i = 0; i < r.vectors.size(); ++i) {
    std::set<int> drawn;
    for (const PartVector& p : r.vectors[i].parts) drawn.insert(p.label);
    EXPECT_TRUE(drawn.count(1)) << "view " << i << " lost the glass";
    if (i == 0) {
      EXPECT_TRUE(drawn.count(2)) << "view 0 lost the beer";
    }
  }
  const auto glass = std::find_if(r.vectors[0].parts.begin(), r.vectors[0].parts.end(), [](const PartVector& p) { return p.label == 1; });
  ASSERT_NE(glass, r.vectors[0].parts.end());
  EXPECT_NEAR(glass->opacity, 0.5, 1e-9);
}

TEST(Pipeline, SpriteSheetFramesAreTheRingsRasters) {
  const fs::path dir = testing::TempDir("pipeline_sprites");
  RunOptions options;
  options.input.size = 128;
  options.grid = "yaw=0:360:45,pitch=0:45:45";
  options.output.keep_rasters = true;
  options.output.export_sprites = dir / "sheet" / "turn.png";
  RunPipeline(testing::SourceDir() / "examples/dolphin.svg", dir / "out", options);
  const nlohmann::json data = nlohmann::json::parse(ReadFileLimited(dir / "sheet" / "turn.json", 1 << 20));
  const cv::Mat atlas = ReadPngRgba(dir / "sheet" / "turn.png");
  EXPECT_EQ(data["meta"]["image"], "turn.png");
  EXPECT_EQ(data["meta"]["size"]["w"], atlas.cols);
  EXPECT_EQ(data["meta"]["size"]["h"], atlas.rows);
  const nlohmann::json manifest = nlohmann::json::parse(ReadFileLimited(dir / "out" / "manifest.json", 1 << 24));
  std::vector<std::string> expected;
  for (int yaw = 0; yaw < 360; yaw += 45) expected.push_back(SpriteName(yaw));
  EXPECT_EQ(data["animations"]["turntable"].get<std::vector<std::string>>(), expected);
  ASSERT_EQ(data["frames"].size(), expected.size());
  cv::Mat used = cv::Mat::zeros(atlas.size(), CV_8U);
  for (const nlohmann::json& v : manifest["views"]) {
    if (v["pitch"].get<double>() != 0) continue;
    const std::string name = SpriteName(v["yaw"].get<double>());
    SCOPED_TRACE(name);
    ASSERT_TRUE(data["frames"].contains(name));
    const nlohmann::json& f = data["frames"][name];
    const cv::Mat raster = ReadPngRgba(dir / "out" / v["raster"].get<std::string>());
    EXPECT_EQ(f["sourceSize"]["w"], raster.cols);
    EXPECT_EQ(f["sourceSize"]["h"], raster.rows);
    const auto rect = [](const nlohmann::json& r) {
      return cv::Rect(r["x"].get<int>(), r["y"].get<int>(), r["w"].get<int>(), r["h"].get<int>());
    };
    const cv::Rect in_atlas = rect(f["frame"]), in_view = rect(f["spriteSourceSize"]);
    ASSERT_EQ(in_atlas.size(), in_view.size());
    EXPECT_EQ(cv::norm(atlas(in_atlas), raster(in_view), cv::NORM_INF), 0);
    cv::Mat alpha;
    cv::extractChannel(raster, alpha, 3);
    EXPECT_EQ(cv::countNonZero(alpha), cv::countNonZero(alpha(in_view))) << "foreground outside the trimmed box";
    EXPECT_TRUE(f["trimmed"].get<bool>());
    EXPECT_EQ(cv::countNonZero(used(in_atlas)), 0) << "frames overlap";
    used(in_atlas).setTo(1);
  }
  // A ring the grid does not have is refused before any work.
  options.output.sprite_pitch = 30;
  EXPECT_THROW(RunPipeline(testing::SourceDir() / "examples/dolphin.svg", dir / "out2", options), InputError);
  EXPECT_FALSE(fs::exists(dir / "out2"));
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
    options.segment.mode = ValueNamed(kSegmentationModeNames, mode, "mode");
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


nlohmann::json ReadManifest(const fs::path& out) {
  std::ifstream in(out / "manifest.json");
  return nlohmann::json::parse(in);
}

// Every lifter (SVG360 §3.1 done elsewhere) feeds the same propagation, vectorization and
// refinement: our own lifted asset exported as Gaussians, as a GLB and as a views folder, then
// run again from each.
TEST(Pipeline, ImportedAssetsWriteConsistentFamilies) {
  const fs::path dir = testing::TempDir("pipeline_import");
  const fs::path svg = testing::SourceDir() / "examples/dolphin.svg";
  RunOptions base;
  base.input.size = 256;
  base.grid = "yaw=0:360:45,pitch=0:45:45";
  RunOptions direct = base;
  direct.output.export_gaussians = dir / "dolphin.ply";
  direct.output.export_gaussians_count = 100000;
  direct.output.export_mesh = dir / "dolphin.glb";
  direct.output.export_views = dir / "views";
  EXPECT_EQ(RunPipeline(svg, dir / "direct", direct).views, 16);

  const auto run = [&](const std::string& lifter, const std::string& name, SegmentationMode mode, bool chosen) {
    RunOptions options = base;
    options.lifter = lifter;
    options.segment.mode = mode;
    options.segmentation_chosen = chosen;
    const RunSummary summary = RunPipeline(svg, dir / name, options);
    EXPECT_EQ(summary.views, 16) << name;
    const nlohmann::json manifest = ReadManifest(dir / name);
    EXPECT_EQ(manifest["lifter"], lifter);
    EXPECT_EQ(manifest["parts"][0]["id"], "p001") << name;  // the input's ids, unchanged
    std::set<std::string> ids;
    for (const auto& p : manifest["parts"]) ids.insert(p["id"].get<std::string>());
    for (const auto& v : manifest["views"]) {
      EXPECT_GT(v["paths"].get<int>(), 0) << name;
      for (const auto& id : v["parts_visible"]) EXPECT_TRUE(ids.count(id.get<std::string>())) << name << " " << id;
    }
    return manifest;
  };
  // Gaussians with their `part` labels: labels by default, propagation when asked, scored
  // against those labels.
  nlohmann::json m = run("ply:" + (dir / "dolphin.ply").string(), "ply_labels", SegmentationMode::kLabels, false);
  EXPECT_EQ(m["import"]["kind"], "gaussians");
  EXPECT_TRUE(m["import"]["has_labels"].get<bool>());
  EXPECT_FALSE(m.contains("segmentation"));
  m = run("ply:" + (dir / "dolphin.ply").string(), "ply_spatial", SegmentationMode::kSpatial, true);
  EXPECT_EQ(m["segmentation"]["read"], "geometric");
  EXPECT_GE(m["segmentation"]["against_asset_labels"]["label_consistency"].get<double>(), 0.85);
  m = run("mesh:" + (dir / "dolphin.glb").string(), "glb_spatial", SegmentationMode::kSpatial, true);
  EXPECT_EQ(m["import"]["faces"].get<size_t>() > 0, true);
  EXPECT_GE(m["segmentation"]["against_asset_labels"]["label_consistency"].get<double>(), 0.85);
  // Views carry no labels: the default switches to spatial, with the geometric read (depth).
  m = run("views:" + (dir / "views").string(), "from_views", SegmentationMode::kLabels, false);
  EXPECT_EQ(m["segmentation"]["mode"], "spatial");
  EXPECT_EQ(m["segmentation"]["read"], "geometric");
  EXPECT_TRUE(m["segmentation"]["against_asset_labels"].is_null());
  EXPECT_GE(m["import"]["alignment"]["silhouette_iou"].get<double>(), 0.98);
  // Without depth PNGs the depth is carved from the silhouettes (the hull read).
  {
    std::ifstream in(dir / "views" / "cameras.json");
    nlohmann::json cameras = nlohmann::json::parse(in);
    for (auto& v : cameras["views"]) v.erase("depth");
    std::ofstream(dir / "views" / "cameras.json") << cameras.dump();
  }
  m = run("views:" + (dir / "views").string(), "from_views_rgb", SegmentationMode::kSpatial, true);
  EXPECT_EQ(m["segmentation"]["read"], "hull");

  // Refused: labels asked of an unlabelled asset; exporting an imported asset.
  RunOptions labels = base;
  labels.lifter = "views:" + (dir / "views").string();
  labels.segmentation_chosen = true;
  EXPECT_THROW(RunPipeline(svg, dir / "refused", labels), InputError);
  RunOptions export_imported = base;
  export_imported.lifter = "ply:" + (dir / "dolphin.ply").string();
  export_imported.output.export_mesh = dir / "again.obj";
  EXPECT_THROW(RunPipeline(svg, dir / "refused", export_imported), InputError);
  EXPECT_FALSE(fs::exists(dir / "refused"));
}

// A skinned glTF (JOINTS_0/WEIGHTS_0) comes in the pose its joints give, as glTF viewers show
// it, not in its bind pose: the true Stegosaurus through `--lifter mesh:` matches its true views
// (gt3d, rendered by Blender from the posed model) at the key views. In the bind pose it scored
// 0.58-0.88 there.
TEST(Pipeline, SkinnedGltfIsPosedByItsJoints) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("gt3d");
  const fs::path model = testing::SharedDataDir() / "gt3d" / "animal-stegosaurus";
  ASSERT_TRUE(fs::exists(model / "model.glb")) << "the ground truth is missing: " << model;
  const std::vector<ViewAngle> key_views = {{0, 0}, {45, 0}, {90, 0}, {180, 0}, {45, 45}, {0, 90}};
  RunOptions options;
  options.lifter = "mesh:" + (model / "model.glb").string();
  options.frame = FrameMode::kInput;
  options.grid.clear();
  for (const ViewAngle& v : key_views)
    options.grid += (options.grid.empty() ? "" : ";") + std::to_string(int(v.yaw)) + "/" + std::to_string(int(v.pitch));
  const StageResults r = RunLiftAndRender(model / "input.svg", options);
  ASSERT_EQ(r.renders.size(), key_views.size());
  const nlohmann::json truth = nlohmann::json::parse(std::ifstream(model / "gt.json"));
  for (size_t k = 0; k < key_views.size(); ++k) {
    const std::string name = std::to_string(int(key_views[k].yaw)) + "/" + std::to_string(int(key_views[k].pitch));
    fs::path file;
    for (const nlohmann::json& view : truth["views"])
      if (view["yaw"] == key_views[k].yaw && view["pitch"] == key_views[k].pitch) file = model / view["file"].get<std::string>();
    ASSERT_FALSE(file.empty()) << "gt.json has no view " << name;
    const NovelViewScore score = ScoreNovelView(ReadPngRgba(file), r.renders[k].rgba);
    EXPECT_GE(score.iou, 0.95) << "view " << name;
    EXPECT_GE(score.color, 0.95) << "view " << name;
    std::printf("  view %s: IoU %.3f, colour %.3f\n", name.c_str(), score.iou, score.color);
  }
}

}  // namespace
}  // namespace svg360

namespace svg360 {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Issue 18: every line icon of ../shared/data/lines takes the line path and writes a family of
// stroked views: no filled path, the input's stroke width in every view, view 0's strokes the
// input's own (stroke-mask IoU at the input's 512 px), as many paths as the input has stroked
// elements (within 2), and every part of view 0 under the same id in its neighbours.
TEST(Pipeline, LineIconsBecomeFamiliesOfStrokedViews) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("lines");
  const std::vector<fs::path> icons = testing::SharedSvgs("lines");
  ASSERT_EQ(icons.size(), 20u);
  const fs::path dir = testing::TempDir("pipeline_lines");
  RunOptions options;
  options.grid = "0/0;15/0;45/0;90/0;180/0;0/15;0/45;0/90";
  options.output.force = true;
  double lowest = 1;
  std::vector<double> ious;
  for (const fs::path& icon : icons) {
    const std::string name = icon.filename().string();
    SCOPED_TRACE(name);
    RunPipeline(icon, dir / name, options);
    const nlohmann::json manifest = ReadManifest(dir / name);
    EXPECT_EQ(manifest["style"], "lines");
    const nlohmann::json family = EvaluateFamily(dir / name);
    const nlohmann::json& lines = family["lines"];
    EXPECT_EQ(lines["filled_paths"], 0);
    EXPECT_TRUE(lines["stroke_width_constant"].get<bool>());
    EXPECT_EQ(lines["stroke_widths"], nlohmann::json::array({2.0}));
    EXPECT_LE(std::abs(lines["view0_paths_minus_input"].get<int>()), 2);
    EXPECT_GE(lines["paths_per_view"]["min"].get<double>(), 1);
    const double iou = lines["view0_stroke_iou"].get<double>();
    // View 0 writes the input's strokes back (issue 36 §4 asks 0.95; 0.9992 the lowest, measured
    // 2026-12-24; traced, home-2's roof showed its fold at 0.849).
    EXPECT_EQ(manifest["lines"]["view_zero"], "the input's strokes");
    EXPECT_GE(iou, 0.99);
    lowest = std::min(lowest, iou);
    ious.push_back(iou);
    EXPECT_GE(family["part_consistency_view0_nbr"]["mean"].get<double>(), 0.6);
  }
  std::cout << "lowest view-0 stroke IoU over the line icons: " << lowest << ", median " << Median(ious) << "\n";
}

// The silhouette (alpha >= 128) of a render: its bounding box and the share of it covered.
struct Silhouette {
  cv::Rect box;
  double box_fill = 0;
};
Silhouette SilhouetteOf(const cv::Mat& rgba) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  const cv::Mat mask = alpha >= 128;
  Silhouette s;
  s.box = cv::boundingRect(mask);
  if (s.box.area() > 0) s.box_fill = double(cv::countNonZero(mask)) / s.box.area();
  return s;
}

// Issue 36 §4: a line-drawn house is a box and a line-drawn truck a box on wheels, not the
// revolved tower and the round capsule they were. Both icons are drawn here in the style of
// Lucide and Tabler (24-unit canvas, stroke 2, round caps): the house a pentagon with a door,
// the truck a cargo box, a cab and two wheels. Seen from above each is a rectangle (a revolved
// house would be a disc, box fill 0.785), and the truck turned a quarter is half as wide as it
// is long. The same house filled is not a line icon, and the rule leaves it alone.
TEST(Pipeline, LineDrawnHouseAndTruckAreBoxes) {
  const fs::path dir = testing::TempDir("pipeline_line_boxes");
  const std::string head = R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24" fill="none" stroke="#000" )"
                           R"(stroke-width="2" stroke-linecap="round" stroke-linejoin="round">)";
  WriteFile(dir / "house.svg", head + R"(<path id="walls" d="M3 10 L12 3 L21 10 V20 H3 Z"/>)"
                                      R"(<path id="door" d="M9 20 V14 H15 V20"/></svg>)");
  WriteFile(dir / "truck.svg", head + R"(<path id="cargo" d="M2 5 H14 V17 H2 Z"/>)"
                                      R"(<path id="cab" d="M14 9 H18 L22 13 V17 H14"/>)"
                                      R"(<circle id="rear" cx="6" cy="18" r="2"/><circle id="front" cx="18" cy="18" r="2"/></svg>)");
  WriteFile(dir / "house-filled.svg", R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 24 24">)"
                                      R"(<path id="walls" d="M3 10 L12 3 L21 10 V20 H3 Z" fill="#c44"/></svg>)");
  RunOptions options;
  options.grid = "0/0;90/0;0/90";
  options.input.size = 256;
  for (const std::string name : {"house", "truck"}) {
    SCOPED_TRACE(name);
    const StageResults r = RunLiftAndRender(dir / (name + ".svg"), options);
    ASSERT_TRUE(r.lines.active);
    EXPECT_TRUE(r.lift_report.cues.drawn_as_lines);
    EXPECT_EQ(r.lift_report.shape, ShapePrior::kExtrude) << r.lift_report.shape_reason;
    ASSERT_EQ(r.renders.size(), 3u);
    const Silhouette front = SilhouetteOf(r.renders[0].rgba), side = SilhouetteOf(r.renders[1].rgba),
                     top = SilhouetteOf(r.renders[2].rgba);
    EXPECT_GE(top.box_fill, 0.9) << "seen from above, a box is a rectangle";
    std::printf("  %s: %s; side width / front width %.2f, top view box fill %.2f\n", name.c_str(),
                r.lift_report.shape_reason.c_str(), double(side.box.width) / front.box.width, top.box_fill);
    if (name == "truck") {
      EXPECT_NE(r.lift_report.shape_reason.find("box on wheels"), std::string::npos) << r.lift_report.shape_reason;
      EXPECT_NEAR(double(side.box.width) / front.box.width, kShortProfileBoxDepth, 0.08);
    }
  }
  const StageResults filled = RunLiftAndRender(dir / "house-filled.svg", options);
  EXPECT_FALSE(filled.lines.active);
  EXPECT_FALSE(filled.lift_report.cues.drawn_as_lines);
}

// The <path> elements of one part's group in a view SVG.
std::vector<pugi::xml_node> PartPaths(const pugi::xml_document& svg, const std::string& id) {
  std::vector<pugi::xml_node> paths;
  for (const pugi::xpath_node& n : svg.select_nodes(("//*[@data-part='" + id + "']//*[local-name()='path']").c_str()))
    paths.push_back(n.node());
  return paths;
}

// Issue 40 §2 / issue 36 §4: on the line path view 0 is the input's own strokes. The cart's frame
// is one path that makes two parts (the basket it encloses, the handle that encloses nothing):
// view 0 cuts that path where the parts meet and writes each piece in its part's group, so view
// 0 re-rendered is the input's strokes and both ids are there, as in the next view. A dashed
// copy cannot be cut exactly, and traces its view 0 as the other views do.
TEST(Pipeline, LineViewZeroIsTheInputsStrokesCutWhereItsPartsMeet) {
  const fs::path cart = testing::SourceDir() / "tests/constructs/stroked-frame-filled-circles.svg";
  RunOptions options;
  options.grid = "0/0;15/0";
  const StageResults r = RunStages(cart, options);
  ASSERT_TRUE(r.lines.active);
  ASSERT_EQ(r.lines.input_strokes.size(), 1u);
  pugi::xml_document view0, view15;
  ASSERT_TRUE(view0.load_string(WriteViewSvg(r.vectors[0], r.parts).c_str()));
  ASSERT_TRUE(view15.load_string(WriteViewSvg(r.vectors[1], r.parts).c_str()));
  const std::vector<pugi::xml_node> basket = PartPaths(view0, "p001"), handle = PartPaths(view0, "p001-2");
  ASSERT_EQ(basket.size(), 1u);
  ASSERT_EQ(handle.size(), 1u);
  const std::string b = basket[0].attribute("d").value(), h = handle[0].attribute("d").value();
  // The input's "M2 3h3l2.5 11h11l2-7H6.5": the handle from its start, the basket on from the cut.
  EXPECT_EQ(h.rfind("M2 3L5 3L", 0), 0u) << h;
  EXPECT_EQ(b.substr(b.size() - 13), "L20.5 7L6.5 7") << b;
  EXPECT_EQ(b.substr(0, b.find('L')), "M" + h.substr(h.rfind('L') + 1)) << "the basket starts where the handle ends";
  EXPECT_EQ(std::string(basket[0].attribute("stroke-width").value()), "2");
  EXPECT_FALSE(PartPaths(view15, "p001-2").empty());
  EXPECT_FALSE(PartPaths(view15, "p001").empty());

  // View 0 over the input's viewBox against the input's strokes and circles.
  const Document& doc = r.drawing.doc;
  const std::string box = std::to_string(doc.view_x) + " " + std::to_string(doc.view_y) + " " +
                          std::to_string(doc.view_width) + " " + std::to_string(doc.view_height);
  view0.document_element().attribute("viewBox").set_value(box.c_str());
  std::ostringstream text;
  view0.save(text);
  const cv::Mat pasted = SvgRenderer(ParseSvg(text.str(), "view0.svg", options.input.load), r.drawing.size()).RenderDocument();
  EXPECT_GE(MaskIou(AlphaMask(r.lines.input_raster), AlphaMask(pasted)), 0.995);

  std::string dashed = doc.text;
  dashed.replace(dashed.find("stroke-width=\"2\""), 16, "stroke-width=\"2\" stroke-dasharray=\"4 1\"");
  const fs::path copy = testing::TempDir("line_view_zero") / "dashed-cart.svg";
  std::ofstream(copy) << dashed;
  const StageResults d = RunStages(copy, options);
  EXPECT_TRUE(d.lines.input_strokes.empty());
  EXPECT_NE(d.lines.input_strokes_why.find("dashes"), std::string::npos) << d.lines.input_strokes_why;
}

}  // namespace
}  // namespace svg360
