#include "svg360/eval/corpus.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

namespace fs = std::filesystem;

TEST(Corpus, BlobIdsAreGitsAndTheExclusionListIsRead) {
  EXPECT_EQ(GitBlobId("hello\n"), "ce013625030ba8dba906f756967f9e9ca394464a");  // git hash-object
  EXPECT_EQ(GitBlobId(""), "e69de29bb2d1d6434b8b29ae775ad8c2e48c5391");
  const fs::path list = fs::temp_directory_path() / ("svg360-excl-" + std::to_string(getpid()));
  std::ofstream(list) << "# comment\nce013625030ba8dba906f756967f9e9ca394464a\n";
  EXPECT_EQ(ReadExclusionList(list), std::set<std::string>{"ce013625030ba8dba906f756967f9e9ca394464a"});
  std::ofstream(list) << "not-an-id\n";
  EXPECT_THROW(ReadExclusionList(list), InputError);
  fs::remove(list);
  EXPECT_EQ(PackCategory("animals_pack"), "animal");
  EXPECT_EQ(PackCategory("modular_dungeon_1"), "kit");
  EXPECT_TRUE(IsValidationPack("fish_pack"));
  EXPECT_FALSE(IsValidationPack("animals_pack"));
}

// The corpus' truth against gt3d's (made in Blender): a gt3d model through `svg360 corpus` gives
// the same 51 views (this checks the truth generator; nothing is fitted on it), its drawing
// overlays its view 0, and a listed blob id or a kit's piece is left out.
TEST(Corpus, ACaseOfAGt3dModelHasGt3dsViewsAndExclusionsHold) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("gt3d");
  const fs::path gt3d = testing::SharedDataDir() / "gt3d" / "furniture-drawer4";
  const fs::path clone = fs::temp_directory_path() / ("svg360-corpus-" + std::to_string(getpid()));
  fs::create_directories(clone / "public" / "glb" / "house_interior_pack");
  fs::copy_file(gt3d / "model.glb", clone / "public" / "glb" / "house_interior_pack" / "Drawer_4.glb");
  fs::copy_file(gt3d / "model.glb", clone / "public" / "glb" / "house_interior_pack" / "Floor_Tile.glb");
  fs::create_directories(clone / "public" / "glb" / "fish_pack");
  fs::copy_file(gt3d / "model.glb", clone / "public" / "glb" / "fish_pack" / "Copy.glb");
  const std::string blob = GitBlobId(ReadFileLimited(gt3d / "model.glb", size_t{64} << 20));

  std::vector<CorpusCase> cases = ListCorpus(clone, {});
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[0].id, "fish_pack__Copy");
  EXPECT_EQ(cases[0].split, "validation");
  EXPECT_EQ(cases[1].status, "ok");
  EXPECT_EQ(cases[1].category, "furniture");
  EXPECT_EQ(cases[1].blob, blob);
  EXPECT_NE(cases[2].status.find("tile"), std::string::npos);
  for (const CorpusCase& c : ListCorpus(clone, {blob})) EXPECT_EQ(c.status.rfind("excluded", 0), 0u) << c.id;

  CorpusOptions options;
  EXPECT_EQ(CheckCorpusModel(cases[1], clone), "ok");
  ASSERT_EQ(WriteCorpusCase(cases[1], clone, clone / "out", options), "ok");
  const fs::path dir = clone / "out" / "house_interior_pack__Drawer_4";
  const nlohmann::json gt = nlohmann::json::parse(ReadFileLimited(dir / "gt.json", size_t{1} << 24));
  EXPECT_EQ(gt["input_axis"], "+z");
  EXPECT_EQ(gt["views"].size(), 51u);
  EXPECT_GE(gt["input_svg"]["check"]["alpha_iou_vs_view0"].get<double>(), 0.97);
  double worst = 1;
  for (int i = 0; i < 51; i += 5) {
    char name[32];
    std::snprintf(name, sizeof name, "views/%03d.png", i);
    cv::Mat ours, truth;
    cv::extractChannel(ReadPngRgba(dir / name), ours, 3);
    cv::extractChannel(ReadPngRgba(gt3d / name), truth, 3);
    const cv::Mat a = ours >= 128, b = truth >= 128;
    worst = std::min(worst, double(cv::countNonZero(a & b)) / cv::countNonZero(a | b));
  }
  EXPECT_GE(worst, 0.99);
  fs::remove_all(clone);
}

// Issue 36 §1: a three-quarter drawing. The case drawn from yaw 30 is the model seen from there:
// its view 0 is the front case's yaw-30 view, pixel for pixel, and its view k the front case's
// at yaw + 30. The true model imported with --drawing-yaw 30 (bench-3d's oracle row on such a
// case) reproduces those views; without it the 24 axis rotations cannot.
TEST(Corpus, AThreeQuarterDrawingsViewsTurnAboutIt) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("gt3d");
  const fs::path gt3d = testing::SharedDataDir() / "gt3d" / "furniture-drawer4";
  const fs::path clone = testing::TempDir("corpus_three_quarter");
  fs::create_directories(clone / "public/glb/house_interior_pack");
  fs::copy_file(gt3d / "model.glb", clone / "public/glb/house_interior_pack/Drawer_4.glb", fs::copy_options::overwrite_existing);
  const std::vector<CorpusCase> cases = ListCorpus(clone, {});
  ASSERT_EQ(cases.size(), 1u);
  CorpusOptions options;
  options.size = 256;
  options.drawing_yaws = {0, 30};
  ASSERT_EQ(WriteCorpusCase(cases[0], clone, clone / "out", options), "ok");
  EXPECT_EQ(TurnedCaseId("a", 30), "a__yaw+30");
  EXPECT_EQ(TurnedCaseId("a", -45), "a__yaw-45");
  const fs::path front = clone / "out" / "house_interior_pack__Drawer_4", turned = clone / "out" / "house_interior_pack__Drawer_4__yaw+30";
  const nlohmann::json gt = nlohmann::json::parse(ReadFileLimited(turned / "gt.json", size_t{1} << 24));
  EXPECT_EQ(gt["drawing_yaw"], 30);
  EXPECT_EQ(gt["id"], "house_interior_pack__Drawer_4__yaw+30");
  // View files by (yaw, pitch) of a case.
  const auto view_file = [](const fs::path& dir, const nlohmann::json& truth, double yaw, double pitch) {
    for (const nlohmann::json& v : truth["views"])
      if (v["yaw"].get<double>() == yaw && v["pitch"].get<double>() == pitch) return dir / v["file"].get<std::string>();
    return fs::path();
  };
  const nlohmann::json front_gt = nlohmann::json::parse(ReadFileLimited(front / "gt.json", size_t{1} << 24));
  const fs::path front_30 = view_file(front, front_gt, 30, 0), front_60 = view_file(front, front_gt, 60, 0);
  ASSERT_FALSE(front_30.empty());
  ASSERT_FALSE(front_60.empty());
  EXPECT_EQ(cv::norm(ReadPngRgba(turned / "views/000.png"), ReadPngRgba(front_30), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ReadPngRgba(view_file(turned, gt, 30, 0)), ReadPngRgba(front_60), cv::NORM_INF), 0);

  RunOptions run;
  run.lifter = "mesh:" + (turned / "model.glb").string();
  run.frame = FrameMode::kInput;
  run.input.size = 256;
  run.grid = "0/0;90/0;0/90";
  const auto worst_iou = [&](const RunOptions& o) {
    const StageResults r = RunLiftAndRender(turned / "input.svg", o);
    double worst = 1;
    const std::vector<std::pair<double, double>> cameras = {{0, 0}, {90, 0}, {0, 90}};
    for (size_t k = 0; k < cameras.size(); ++k) {
      cv::Mat ours, truth;
      cv::extractChannel(r.renders[k].rgba, ours, 3);
      cv::extractChannel(ReadPngRgba(view_file(turned, gt, cameras[k].first, cameras[k].second)), truth, 3);
      const cv::Mat a = ours >= 128, b = truth >= 128;
      worst = std::min(worst, double(cv::countNonZero(a & b)) / cv::countNonZero(a | b));
    }
    return worst;
  };
  const double without = worst_iou(run);
  run.import.drawing_yaw = 30;
  const double with = worst_iou(run);
  std::printf("  oracle on the yaw-30 drawing: worst IoU of views 0, yaw 90, top %.3f (without --drawing-yaw %.3f)\n", with, without);
  EXPECT_GE(with, 0.95);
  EXPECT_LT(without, with - 0.05);
  fs::remove_all(clone);
}

}  // namespace
}  // namespace svg360
