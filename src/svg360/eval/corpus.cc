#include "svg360/eval/corpus.h"

#include <openssl/sha.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "svg360/camera/camera.h"
#include "svg360/color/color.h"
#include "svg360/import/import.h"
#include "svg360/render/rasterizer.h"
#include "svg360/svg/renderer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/text.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

namespace fs = std::filesystem;

void CorpusOptions::Check() const {
  CheckOption(size >= 64 && size <= 2048, "--size", "must be 64 to 2048");
  CheckOption(ortho_units > 2, "--ortho-units", "must exceed 2 (the bounding sphere's diameter)");
  CheckOption(per_pack >= 0, "--per-pack", "must be 0 (all) or more");
  CheckOption(!drawing_yaws.empty(), "--drawing-yaws", "needs at least one yaw");
  for (size_t i = 0; i < drawing_yaws.size(); ++i) {
    CheckOption(drawing_yaws[i] >= -90 && drawing_yaws[i] <= 90, "--drawing-yaws", "each must be -90 to 90 degrees");
    CheckOption(std::count(drawing_yaws.begin(), drawing_yaws.end(), drawing_yaws[i]) == 1, "--drawing-yaws", "are listed twice");
  }
}

std::string PackCategory(const std::string& pack) {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"animals", "animal"}, {"dinosaurs", "animal"}, {"fish", "animal"}, {"easy_enemies", "character"},
      {"modular_men", "character"}, {"modular_women", "character"}, {"single_knight", "character"},
      {"buildings", "building"}, {"medieval_village", "building"}, {"modular_", "kit"},
      {"crops", "plant"}, {"nature", "plant"}, {"house_interior", "furniture"},
      {"weapons", "item"}, {"guns", "item"}, {"rpg_items", "item"}, {"survival", "item"},
      {"ships", "vehicle"}, {"spaceships", "vehicle"}, {"tank", "vehicle"}, {"street", "item"},
      {"mech", "vehicle"}, {"cyberpunk", "item"}, {"platformer", "item"}, {"real_time_strategy", "building"},
      {"ultimate_space", "item"}};
  for (const auto& [prefix, category] : table)
    if (pack.find(prefix) != std::string::npos) return category;
  return "other";
}

bool IsValidationPack(const std::string& pack) {
  static const std::set<std::string> validation = {"dinosaurs_pack", "fish_pack", "buildings_pack_2", "simple_nature_pack",
                                                   "street_pack", "medieval_weapons_pack", "ships_pack", "survival_pack"};
  return validation.count(pack) > 0;
}

std::string GitBlobId(const std::string& bytes) {
  const std::string data = "blob " + std::to_string(bytes.size()) + std::string(1, '\0') + bytes;
  unsigned char digest[SHA_DIGEST_LENGTH];
  SHA1(reinterpret_cast<const unsigned char*>(data.data()), data.size(), digest);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : digest) out += {hex[c >> 4], hex[c & 15]};
  return out;
}

std::set<std::string> ReadExclusionList(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot read the exclusion list");
  std::set<std::string> ids;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::string id = line.substr(0, line.find_first_of(" \t\r"));
    if (id.size() != 40 || id.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw InputError(file.string() + ": '" + line + "' is not a blob id");
    ids.insert(id);
  }
  return ids;
}

namespace {

// Rule 2's file names: pieces of a kit, not objects.
bool IsKitPiece(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* word : {"tile", "wall", "floor", "terrain", "path", "stairs", "fence", "ground", "corner", "plane", "street_",
                           "streets_", "road"})
    if (name.find(word) != std::string::npos) return true;
  return false;
}

std::string Slug(const std::string& text) {
  std::string s;
  for (const char c : text) s += std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(c)) : '-';
  return s;
}

}  // namespace

std::vector<CorpusCase> ListCorpus(const fs::path& clone, const std::set<std::string>& excluded) {
  const fs::path root = clone / "public" / "glb";
  if (!fs::is_directory(root)) throw InputError(clone.string() + ": not a clone of quaternius-showcase (no public/glb)");
  std::vector<CorpusCase> cases;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().extension() != ".glb") continue;
    CorpusCase c;
    c.source = fs::relative(e.path(), clone).generic_string();
    c.pack = fs::relative(e.path(), root).begin()->string();
    c.id = c.pack + "__" + e.path().stem().string();
    c.category = PackCategory(c.pack);
    c.split = IsValidationPack(c.pack) ? "validation" : "train";
    c.blob = GitBlobId(ReadFileLimited(e.path(), size_t{256} << 20));
    if (excluded.count(c.blob)) c.status = "excluded: an evaluation model or a variant (exclusion list)";
    else if (c.category == "kit" || c.pack == "modular_men" || c.pack == "modular_women")
      c.status = "left out: a pack of modules or of characters in T-pose";
    else if (IsKitPiece(e.path().stem().string())) c.status = "left out: a tile, wall, floor, terrain, fence or road piece";
    else c.status = "ok";
    cases.push_back(c);
  }
  std::sort(cases.begin(), cases.end(), [](const CorpusCase& a, const CorpusCase& b) { return a.source < b.source; });
  return cases;
}

namespace {

// Bounding-box centre at the origin, bounding sphere radius 1 (gt3d's normalisation).
void Normalise(Mesh& mesh) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (const Eigen::Vector3f& p : mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3f centre = 0.5f * (lo + hi);
  float radius = 0;
  for (const Eigen::Vector3f& p : mesh.positions) radius = std::max(radius, (p - centre).norm());
  for (Eigen::Vector3f& p : mesh.positions) p = (p - centre) / std::max(radius, 1e-9f);
}

void TurnAboutUp(Mesh& mesh, int quarter_turns) {
  const Eigen::Matrix3f r = Eigen::AngleAxisf(float(quarter_turns * M_PI / 2), Eigen::Vector3f::UnitY()).toRotationMatrix();
  for (Eigen::Vector3f& p : mesh.positions) p = r * p;
}

void SetFrame(Asset3D& asset, int size, double ortho_units) {
  asset.size = asset.view_size = size;
  asset.scale = size / ortho_units;
  asset.center = asset.input_center = {size / 2.0, size / 2.0};
  asset.bounding_radius = 1;
}

int Coverage(const cv::Mat& rgba) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  return cv::countNonZero(alpha >= 128);
}

// Quarter turns q about the up axis bring the file's kSideOfTurn[q] side to the input camera.
const char* const kSideOfTurn[] = {"+z", "-x", "-z", "+x"};

// The quarter turn whose input view covers most (the largest horizontal side view; on a tie
// within 0.5 % the earlier of the file's +z, +x, -z, -x). `areas` gets each side's pixels at
// 128 px, in kSideOfTurn's order.
int LargestSideTurn(const Asset3D& asset, std::vector<int>& areas) {
  RenderOptions quick;
  quick.supersample = 1;
  quick.keep_samples = false;
  for (int q = 0; q < 4; ++q) {
    Asset3D turned = asset;
    TurnAboutUp(turned.mesh, q);
    SetFrame(turned, 128, 2.1);
    areas.push_back(Coverage(RenderView(turned, CameraFor(turned, {0, 0}), quick).rgba));
  }
  int best = 0;
  for (const int q : {3, 2, 1})  // +x, -z, -x after +z
    if (areas[q] > areas[best] * 1.005) best = q;
  return best;
}

// One <path> per connected region of one material in `view`, far to near by median depth, under a
// <title> naming the model (its file stem, as icon sets name their files: the lift reads names).
std::string TraceDrawing(const ViewRender& view, const std::vector<MeshMaterial>& materials, int size, const std::string& title,
                         nlohmann::json& regions) {
  struct Region {
    std::string id, fill, d;
    float depth;
    int pixels;
  };
  std::vector<Region> found;
  double min_label = 0, max_label = 0;
  cv::minMaxLoc(view.labels, &min_label, &max_label);
  for (int label = 1; label <= int(max_label); ++label) {
    cv::Mat mask = view.labels == label, components;
    const int n = cv::connectedComponents(mask, components, 8, CV_32S);
    for (int k = 1; k < n; ++k) {
      const cv::Mat region = components == k;
      const int pixels = cv::countNonZero(region);
      if (pixels < 4) continue;
      std::vector<float> depths;
      cv::Vec3d colour(0, 0, 0);
      for (int y = 0; y < region.rows; ++y)
        for (int x = 0; x < region.cols; ++x)
          if (region.at<uint8_t>(y, x)) {
            depths.push_back(view.depth.at<float>(y, x));
            const cv::Vec4b& c = view.rgba.at<cv::Vec4b>(y, x);
            colour += cv::Vec3d(c[0], c[1], c[2]);
          }
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      Region r;
      r.depth = depths[depths.size() / 2];
      r.pixels = pixels;
      const Rgb rgb{uint8_t(std::lround(colour[0] / pixels)), uint8_t(std::lround(colour[1] / pixels)), uint8_t(std::lround(colour[2] / pixels))};
      r.fill = ToHex(rgb);
      for (const Subpath& s : TraceMask(region, {0, 0}, TraceOptions{})) r.d += s.d;
      r.id = Slug(size_t(label - 1) < materials.size() && !materials[label - 1].name.empty() ? materials[label - 1].name : "part");
      if (!r.d.empty()) found.push_back(r);
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const Region& a, const Region& b) { return a.depth > b.depth; });
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + std::to_string(size) + " " +
                    std::to_string(size) + "\" width=\"" + std::to_string(size) + "\" height=\"" + std::to_string(size) + "\">\n";
  svg += "  <title>" + XmlEscape(title) + "</title>\n";
  char id[32];
  for (size_t i = 0; i < found.size(); ++i) {
    std::snprintf(id, sizeof id, "r%02zu-", i);
    const std::string element = id + found[i].id;
    svg += "  <path id=\"" + element + "\" fill=\"" + found[i].fill + "\" d=\"" + found[i].d + "\"/>\n";
    regions.push_back({{"element_id", element}, {"fill", found[i].fill}, {"pixels", found[i].pixels}, {"median_depth", found[i].depth}});
  }
  return svg + "</svg>\n";
}

double AlphaIou(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat aa, ba;
  cv::extractChannel(a, aa, 3);
  cv::extractChannel(b, ba, 3);
  const cv::Mat ma = aa >= 128, mb = ba >= 128;
  const int u = cv::countNonZero(ma | mb);
  return u ? double(cv::countNonZero(ma & mb)) / u : 1;
}

}  // namespace

namespace {

// Rules 3-4 on the model itself: "ok" or why not; `asset` is left normalised and turned so that
// its largest side faces the input camera (`turn`, `areas` as LargestSideTurn gives them).
std::string CheckModel(const fs::path& file, Asset3D& asset, int& turn, std::vector<int>& areas) {
  asset = ReadMeshAsset(file);
  for (const MeshMaterial& m : asset.materials)
    if (!m.texture.empty()) return "left out: a textured material (not flat colours)";
  for (size_t k = 0; k < asset.materials.size(); ++k) asset.materials[k].part_label = int(k) + 1;  // labels = materials
  asset.has_labels = true;
  Normalise(asset.mesh);
  turn = LargestSideTurn(asset, areas);
  if (areas[turn] < 0.01 * 128 * 128) return "left out: its input view covers under 1 % of the canvas";
  TurnAboutUp(asset.mesh, turn);
  return "ok";
}

}  // namespace

std::string CheckCorpusModel(const CorpusCase& c, const fs::path& clone) {
  Asset3D asset;
  int turn = 0;
  std::vector<int> areas;
  return CheckModel(clone / c.source, asset, turn, areas);
}

std::string TurnedCaseId(const std::string& id, int drawing_yaw) {
  if (drawing_yaw == 0) return id;
  return id + "__yaw" + (drawing_yaw > 0 ? "+" : "-") + std::to_string(std::abs(drawing_yaw));
}

namespace {

// One case of `asset` (normalised, its largest side at yaw 0) drawn from `drawing_yaw`: the
// drawing traced from the view at that yaw, the true views at the default grid turned by it.
void WriteCaseFolder(const Asset3D& asset, const CorpusCase& c, const fs::path& clone, const fs::path& out,
                     const CorpusOptions& options, int drawing_yaw, int turn, const std::vector<int>& areas) {
  std::vector<ViewAngle> grid = DefaultGrid(), cameras = grid;
  for (ViewAngle& v : cameras) v.yaw += drawing_yaw;
  RenderOptions render;
  render.keep_samples = false;
  const std::vector<ViewRender> views = RenderViews(asset, cameras, render);
  const std::string id = TurnedCaseId(c.id, drawing_yaw);

  nlohmann::json regions = nlohmann::json::array();
  const std::string svg = TraceDrawing(views[0], asset.materials, options.size, fs::path(c.source).stem().string(), regions);
  const double iou = AlphaIou(SvgRenderer(ParseSvg(svg, id + "/input.svg", LoadOptions{}), options.size).RenderDocument(), views[0].rgba);
  AtomicOutputDir dir(out / id, /*force=*/true);
  fs::create_directories(dir.path() / "views");
  nlohmann::json view_list = nlohmann::json::array();
  char name[32];
  for (size_t i = 0; i < views.size(); ++i) {
    std::snprintf(name, sizeof name, "views/%03zu.png", i);
    WritePng(dir.path() / name, views[i].rgba);
    view_list.push_back({{"index", i}, {"yaw", grid[i].yaw}, {"pitch", grid[i].pitch}, {"file", name}});
  }
  WriteFile(dir.path() / "input.svg", svg);
  fs::copy_file(clone / c.source, dir.path() / "model.glb");

  const nlohmann::json gt = {
      {"id", id}, {"source", c.source}, {"blob", c.blob}, {"pack", c.pack}, {"category", c.category}, {"split", c.split},
      {"size", options.size}, {"ortho_scale_units", options.ortho_units}, {"px_per_unit", options.size / options.ortho_units},
      {"input_axis", kSideOfTurn[turn]}, {"drawing_yaw", drawing_yaw},
      {"axis_areas_128px", {{"+z", areas[0]}, {"-x", areas[1]}, {"-z", areas[2]}, {"+x", areas[3]}}},
      {"triangles", asset.mesh.faces.size()}, {"materials", asset.materials.size()},
      {"render", "svg360 corpus: svg360's glTF import and rasterizer, flat base colours, 3x3 supersampling"},
      {"input_svg", {{"file", "input.svg"}, {"regions", regions}, {"paint_order", "far to near by median depth"},
                     {"check", {{"alpha_iou_vs_view0", iou}}}}},
      {"views", view_list}};
  WriteFile(dir.path() / "gt.json", gt.dump(1) + "\n");
  dir.Commit();
}

}  // namespace

std::string WriteCorpusCase(const CorpusCase& c, const fs::path& clone, const fs::path& out, const CorpusOptions& options) {
  Asset3D asset;
  int turn = 0;
  std::vector<int> areas;
  if (const std::string status = CheckModel(clone / c.source, asset, turn, areas); status != "ok") return status;
  SetFrame(asset, options.size, options.ortho_units);
  for (const int yaw : options.drawing_yaws) WriteCaseFolder(asset, c, clone, out, options, yaw, turn, areas);
  return "ok";
}

}  // namespace svg360
