#include "svg360/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <pugixml.hpp>
#include <set>

#include "svg360/color/color.h"
#include "svg360/eval/roundtrip.h"
#include "svg360/pipeline/manifest.h"
#include "svg360/svg/drawing.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

struct ViewInfo {
  double yaw = 0, pitch = 0;
  int paths = 0;
  int filled_paths = 0, stroked_paths = 0;  // paths with a fill colour; with fill none and a stroke
  std::map<std::string, double> part_stroke_width;  // of each part's stroked path, in user units
  std::set<Rgb> colors;
  std::map<std::string, Rgb> part_color;  // bottom layer colour of each part
  cv::Mat raster;
};

double SymmetricPaletteDistance(const std::set<Rgb>& a, const std::set<Rgb>& b) {
  if (a.empty() || b.empty()) return 0;
  auto one_way = [](const std::set<Rgb>& from, const std::set<Rgb>& to) {
    double sum = 0;
    for (const Rgb& c : from) {
      double best = 1e9;
      for (const Rgb& d : to) best = std::min(best, DeltaE2000(c, d));
      sum += best;
    }
    return sum / from.size();
  };
  return 0.5 * (one_way(a, b) + one_way(b, a));
}

nlohmann::json Summary(const std::vector<double>& v) {
  if (v.empty()) return {{"mean", nullptr}, {"min", nullptr}, {"max", nullptr}, {"n", 0}};
  double sum = 0;
  for (double x : v) sum += x;
  return {{"mean", sum / v.size()},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())},
          {"n", v.size()}};
}

}  // namespace

std::vector<std::pair<int, int>> AdjacentViews(const std::vector<std::pair<double, double>>& views) {
  std::vector<std::pair<int, int>> pairs;
  std::map<double, std::vector<int>> rings, columns;
  for (int i = 0; i < int(views.size()); ++i) {
    rings[views[i].second].push_back(i);
    if (std::abs(std::abs(views[i].second) - 90) > 1e-9) columns[std::fmod(views[i].first + 360, 360)].push_back(i);
  }
  for (auto& [pitch, ring] : rings) {
    if (ring.size() < 2) continue;
    std::sort(ring.begin(), ring.end(), [&](int a, int b) { return views[a].first < views[b].first; });
    for (size_t k = 0; k + 1 < ring.size(); ++k) pairs.push_back({ring[k], ring[k + 1]});
    if (ring.size() > 2) pairs.push_back({ring.back(), ring.front()});
  }
  for (auto& [yaw, column] : columns) {
    std::sort(column.begin(), column.end(), [&](int a, int b) { return views[a].second < views[b].second; });
    for (size_t k = 0; k + 1 < column.size(); ++k) pairs.push_back({column[k], column[k + 1]});
  }
  return pairs;
}

cv::Rect InputCanvasPixels(const nlohmann::json& manifest, cv::Size raster) {
  const cv::Rect all(0, 0, raster.width, raster.height);
  const nlohmann::json rect = manifest.value("frame", nlohmann::json::object()).value("input_rect", nlohmann::json());
  if (!rect.is_array() || rect.size() != 4) return all;
  const cv::Rect r(int(std::lround(rect[0].get<double>())), int(std::lround(rect[1].get<double>())),
                   int(std::lround(rect[2].get<double>())), int(std::lround(rect[3].get<double>())));
  const cv::Rect inside = r & all;
  return inside.area() > 0 ? inside : all;
}

namespace {

// What a line family (issue 18) must hold: view 0's strokes against the input's (the front
// alpha IoU, over the input's canvas at its own scale: 512 px for a 512 px run), its path count
// against the input's stroked elements, one stroke width in every view, no filled path.
nlohmann::json LineFamilyMetrics(const nlohmann::json& manifest, const std::vector<ViewInfo>& views,
                                 const nlohmann::json& family) {
  const int input_paths = manifest.value("lines", nlohmann::json::object()).value("input_paths", 0);
  std::set<double> widths;
  std::map<std::string, std::set<double>> part_widths;
  int filled = 0;
  std::vector<double> paths;
  for (const ViewInfo& v : views) {
    for (const auto& [part, width] : v.part_stroke_width) {
      widths.insert(width);
      part_widths[part].insert(width);
    }
    filled += v.filled_paths;
    paths.push_back(v.paths);
  }
  bool constant = true;  // every part strokes with one width in every view
  for (const auto& [part, w] : part_widths) constant = constant && w.size() == 1;
  nlohmann::json out = {{"input_paths", input_paths},
                        {"view0_paths", views[0].paths},
                        {"view0_paths_minus_input", views[0].paths - input_paths},
                        {"paths_per_view", Summary(paths)},
                        {"stroke_widths", std::vector<double>(widths.begin(), widths.end())},
                        {"stroke_width_constant", constant},
                        {"filled_paths", filled}};
  if (family.contains("front")) out["view0_stroke_iou"] = family["front"]["alpha_iou"];
  // Adjacent views of thin lines barely overlap when they move by a stroke width, so their
  // silhouette IoU says little: the share of ink within half a stroke width of the other view's.
  const double width_px = manifest["lines"].value("stroke_width_px", 1.0);
  const int radius = std::max(1, static_cast<int>(std::lround(0.5 * width_px)));
  std::vector<std::pair<double, double>> angles;
  for (const ViewInfo& v : views) angles.push_back({v.yaw, v.pitch});
  std::vector<double> agreement;
  for (const auto& [a, b] : AdjacentViews(angles))
    agreement.push_back(MaskAgreementWithin(AlphaMask(views[a].raster), AlphaMask(views[b].raster), radius));
  out["stroke_agreement_within_half_width_nbr"] = Summary(agreement);
  return out;
}

// A path's fill colour: its fill attribute's, or for a gradient of the same document (ours
// reference one in the part's group) the mean of its stops' colours, the same in every view.
std::optional<CssColor> FillColor(const pugi::xml_document& doc, const pugi::xml_node& path) {
  const std::string fill = path.attribute("fill").value();
  if (fill.rfind("url(#", 0) != 0) return ParseCssColor(fill);
  const std::string id = ReferenceId(fill);
  const pugi::xml_node gradient = doc.find_node([&](const pugi::xml_node& n) { return id == n.attribute("id").value(); });
  double sum[3] = {0, 0, 0};
  int stops = 0;
  for (pugi::xml_node stop = gradient.child("stop"); stop; stop = stop.next_sibling("stop")) {
    const std::optional<CssColor> c = ParseCssColor(stop.attribute("stop-color").value());
    if (!c) continue;
    sum[0] += c->rgb.r, sum[1] += c->rgb.g, sum[2] += c->rgb.b;
    ++stops;
  }
  if (stops == 0) return std::nullopt;
  auto mean = [&](int i) { return uint8_t(std::lround(sum[i] / stops)); };
  return CssColor{{mean(0), mean(1), mean(2)}, 1.0};
}

// One view SVG of a family: its paths (every filled <path> and, in line families, every stroked
// one, wherever it is: our views group them by part in <g data-part>; other tracers' SVGs, as
// the baselines of the comparison, need not), their colours, and its librsvg raster.
ViewInfo ReadView(const fs::path& folder, const nlohmann::json& v, int size) {
  ViewInfo info;
  info.yaw = v["yaw"].get<double>();
  info.pitch = v["pitch"].get<double>();
  const fs::path file = folder / v["file"].get<std::string>();
  const std::string text = ReadFileLimited(file, size_t{256} << 20);
  pugi::xml_document doc;
  if (!doc.load_string(text.c_str())) throw InputError(file.string() + ": not valid XML");
  for (const pugi::xpath_node& node : doc.select_nodes("//path")) {
    const pugi::xml_node path = node.node();
    auto c = FillColor(doc, path);
    if (c) {
      ++info.filled_paths;
    } else {
      // A stroked path (line icons): its colour is its stroke's.
      c = ParseCssColor(path.attribute("stroke").value());
      if (!c) continue;
      ++info.stroked_paths;
      const char* part = path.parent().attribute("data-part").value();
      info.part_stroke_width[*part ? part : "?"] = path.attribute("stroke-width").as_double(1.0);
    }
    ++info.paths;
    info.colors.insert(c->rgb);
    // Its part: the nearest group that names one (an image part's path is in its clipPath).
    pugi::xml_node g = path.parent();
    while (g && !g.attribute("data-part")) g = g.parent();
    const char* part = g.attribute("data-part").value();
    if (*part && !info.part_color.count(part)) info.part_color[part] = c->rgb;
  }
  InputOptions options;
  options.size = size;
  info.raster = SvgRenderer(ParseSvg(text, file.string(), options.load), size).RenderDocument();
  return info;
}

// RMSE_path: spread of per-view path counts around the family mean (the headline: a family
// whose views all have the same number of paths edits alike), and against the input's count.
nlohmann::json PathCountSpread(const std::vector<ViewInfo>& views, int input_elements) {
  double mean_paths = 0;
  for (const ViewInfo& v : views) mean_paths += v.paths;
  mean_paths /= views.size();
  double spread = 0, vs_input = 0;
  for (const ViewInfo& v : views) {
    spread += std::pow(v.paths - mean_paths, 2);
    vs_input += std::pow(v.paths - input_elements, 2);
  }
  return {{"headline", "spread_around_family_mean"},
          {"spread_around_family_mean", std::sqrt(spread / views.size())},
          {"vs_input_elements", std::sqrt(vs_input / views.size())},
          {"input_elements", input_elements},
          {"mean_paths_per_view", mean_paths}};
}

// Between adjacent views: colour count and palette drift, silhouette IoU and SSIM; per part its
// colour in every view against the input's; the share of view 0's parts its neighbours keep.
void NeighbourMetrics(const std::vector<ViewInfo>& views, const std::map<std::string, Rgb>& input_color,
                      nlohmann::json& out) {
  std::vector<std::pair<double, double>> angles;
  for (const ViewInfo& v : views) angles.push_back({v.yaw, v.pitch});
  const auto pairs = AdjacentViews(angles);
  std::vector<double> color_count_delta, palette_drift, silhouette_iou, ssim;
  for (const auto& [a, b] : pairs) {
    color_count_delta.push_back(std::abs(double(views[a].colors.size()) - double(views[b].colors.size())));
    palette_drift.push_back(SymmetricPaletteDistance(views[a].colors, views[b].colors));
    silhouette_iou.push_back(MaskIou(AlphaMask(views[a].raster), AlphaMask(views[b].raster)));
    ssim.push_back(Ssim(views[a].raster, views[b].raster));
  }
  std::vector<double> part_drift;
  for (const ViewInfo& v : views)
    for (const auto& [id, c] : v.part_color)
      if (input_color.count(id)) part_drift.push_back(DeltaE2000(c, input_color.at(id)));
  std::vector<double> consistency;
  for (const auto& [a, b] : pairs) {
    if (a != 0 && b != 0) continue;
    const ViewInfo& other = views[a == 0 ? b : a];
    int kept = 0;
    for (const auto& [id, c] : views[0].part_color) kept += other.part_color.count(id);
    if (!views[0].part_color.empty()) consistency.push_back(double(kept) / views[0].part_color.size());
  }
  out["adjacent_pairs"] = pairs.size();
  out["delta_n_color_nbr"] = Summary(color_count_delta);
  out["delta_e2000_palette_drift_nbr"] = Summary(palette_drift);
  out["delta_e2000_part_vs_input"] = Summary(part_drift);
  out["continuity"] = {{"silhouette_iou_nbr", Summary(silhouette_iou)}, {"ssim_nbr", Summary(ssim)}};
  out["part_consistency_view0_nbr"] = Summary(consistency);
}

// Front view against the input as seen in the views' frame (reference.png), over the input's
// own canvas where the manifest says where that lies (issue 17 §1). Null without a reference.
nlohmann::json FrontMetrics(const fs::path& folder, const nlohmann::json& manifest, const ViewInfo& view0) {
  if (!fs::exists(folder / "reference.png")) return nullptr;
  cv::Mat reference = ReadPngRgba(folder / "reference.png"), front = view0.raster;
  if (reference.size() != front.size()) return nullptr;
  const cv::Rect canvas = InputCanvasPixels(manifest, front.size());
  reference = reference(canvas);
  front = front(canvas);
  const cv::Mat fa = AlphaMask(reference), fb = AlphaMask(front);
  return {{"ssim", Ssim(reference, front)},
          {"mean_delta_e2000_foreground", MeanDeltaE(reference, front, fa)},
          {"alpha_iou", MaskIou(fa, fb)},
          {"paths", view0.paths},
          {"over", {canvas.x, canvas.y, canvas.width, canvas.height}}};
}

}  // namespace

nlohmann::json EvaluateFamily(const fs::path& folder) {
  const nlohmann::json manifest = ReadManifest(folder);
  const int size = manifest["size"].get<int>();
  std::map<std::string, Rgb> input_color;
  int input_elements = 0;
  for (const auto& p : manifest["parts"]) {
    if (p.value("removed", false)) continue;
    input_color[p["id"].get<std::string>()] = ParseCssColor(p["color"].get<std::string>())->rgb;
    ++input_elements;
  }
  std::vector<ViewInfo> views;
  for (const auto& v : manifest["views"]) views.push_back(ReadView(folder, v, size));
  if (views.empty()) throw InputError((folder / "manifest.json").string() + ": no views");

  nlohmann::json out = {{"views", views.size()}, {"rmse_path", PathCountSpread(views, input_elements)}};
  NeighbourMetrics(views, input_color, out);
  out["not_computed"] = "DINOv2 and DreamSim need model weights that cannot be downloaded here";
  if (nlohmann::json front = FrontMetrics(folder, manifest, views[0]); !front.is_null()) out["front"] = front;
  if (manifest.value("style", "fills") == "lines") out["lines"] = LineFamilyMetrics(manifest, views, out);
  return out;
}

}  // namespace svg360
