// `svg360 ablation`'s work (ablation.h): each file lifted and rendered once through the pipeline's
// driver (RunLiftAndRender), then every propagation mode on its views, scored against the
// asset's own part ids.
#include "svg360/eval/ablation.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <sstream>
#include <thread>

#include "svg360/camera/camera.h"
#include "svg360/eval/metrics.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

struct ModeSpec {
  std::string name;
  SegmentationMode mode;
  MemoryRead read;
};

const std::vector<ModeSpec>& AllModes() {
  static const std::vector<ModeSpec> modes = {
      {"spatial/geometric", SegmentationMode::kSpatial, MemoryRead::kGeometric},
      {"spatial/appearance", SegmentationMode::kSpatial, MemoryRead::kAppearance},
      {"spatial/hull", SegmentationMode::kSpatial, MemoryRead::kHull},
      {"tracking/geometric", SegmentationMode::kTracking, MemoryRead::kGeometric},
      {"tracking/appearance", SegmentationMode::kTracking, MemoryRead::kAppearance},
      {"auto", SegmentationMode::kAuto, MemoryRead::kGeometric},
      {"none", SegmentationMode::kNone, MemoryRead::kGeometric},
  };
  return modes;
}

// Mode -> figure -> one value per file.
using ModeStats = std::map<std::string, std::map<std::string, std::vector<double>>>;

// The whole pipeline with one mode's options, and eval's family metrics of its SVGs (into `j`
// and the mode's stats).
void AddSvgMetrics(const fs::path& file, const RunOptions& run, nlohmann::json& j, std::map<std::string, std::vector<double>>& st) {
  std::string pattern = (fs::temp_directory_path() / "svg360-ablation-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder");
  const fs::path out = pattern;
  RunPipeline(file, out / "family", run);
  const nlohmann::json metrics = EvaluateFamily(out / "family");
  fs::remove_all(out);
  const auto mean_or_zero = [&](const char* key) {
    return metrics[key]["mean"].is_null() ? 0.0 : metrics[key]["mean"].get<double>();
  };
  const double rmse = metrics["rmse_path"]["spread_around_family_mean"].get<double>();
  const double dn = mean_or_zero("delta_n_color_nbr"), de = mean_or_zero("delta_e2000_palette_drift_nbr");
  const double paths = metrics["rmse_path"]["mean_paths_per_view"].get<double>();
  j["svg"] = {{"rmse_path", rmse}, {"delta_n_color_nbr", dn}, {"delta_e2000_drift_nbr", de}, {"paths_per_view", paths}};
  st["rmse_path"].push_back(rmse);
  st["delta_n_color_nbr"].push_back(dn);
  st["delta_e2000_drift_nbr"].push_back(de);
  st["paths_per_view"].push_back(paths);
}

// One file: lifted and rendered once, then every mode propagates over its views. Returns the
// file's row; adds to each mode's stats.
nlohmann::json AblateFile(const fs::path& file, const std::vector<ModeSpec>& modes, const AblationOptions& options,
                          ModeStats& stats) {
  spdlog::info("ablation: {}", file.filename().string());
  RunOptions run;
  run.input.size = options.size;
  run.grid = options.grid;
  run.lift.depth_model = options.depth_model;
  run.frame = FrameMode::kFit;
  run.threads = options.threads;
  const StageResults lifted = RunLiftAndRender(file, run);
  const std::vector<SegmentView> views = SegmentViewsFor(lifted.asset, lifted.renders);
  std::vector<cv::Mat> truth;
  for (const ViewRender& r : lifted.renders) truth.push_back(r.labels);
  nlohmann::json row = {{"file", file.filename().string()}, {"parts", lifted.drawing.parts.size()}};
  for (const ModeSpec& m : modes) {
    SegmentOptions segment = options.segment;
    segment.mode = m.mode;
    segment.read = m.read;
    const KeyFrame key = KeyFrameFor(lifted.drawing, lifted.asset, lifted.renders[0].rgba, segment);
    const auto start = std::chrono::steady_clock::now();
    const FamilySegmentation s = SegmentFamily(views, key.labels, key.parts, segment, key.layers);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const SegmentationScore score = ScoreSegmentation(s.labels, truth);
    int discovered = 0;
    for (const FamilyPart& p : s.parts) discovered += p.input_label == 0;
    nlohmann::json j = {{"mean_iou", score.mean_iou},
                        {"mean_view_iou", score.mean_view_iou},
                        {"label_consistency", score.label_consistency},
                        {"parts", s.parts.size()},
                        {"discovered_parts", discovered},
                        {"seconds", seconds}};
    for (const SegmentationScore::Part& part : score.parts)
      j["part_iou"].push_back({{"id", part.id}, {"iou", part.iou}, {"pixels", part.pixels}});
    auto& st = stats[m.name];
    st["mean_iou"].push_back(score.mean_iou);
    st["mean_view_iou"].push_back(score.mean_view_iou);
    st["label_consistency"].push_back(score.label_consistency);
    st["discovered_parts"].push_back(discovered);
    st["seconds"].push_back(seconds);
    if (options.svg_metrics) {
      RunOptions family = run;
      family.frame = RunOptions{}.frame;  // the family as `svg360 run` writes it
      family.segment = segment;
      AddSvgMetrics(file, family, j, st);
    }
    row[m.name] = j;
    spdlog::info("  {:<20} mIoU {:.3f}  view mIoU {:.3f}  consistency {:.3f}  {:.2f} s", m.name, score.mean_iou,
                 score.mean_view_iou, score.label_consistency, seconds);
  }
  return row;
}

// The Markdown report; fills `summary` (per mode: each figure's median, mean, min and max).
std::string AblationMarkdown(const std::vector<ModeSpec>& modes, ModeStats& stats, const nlohmann::json& per_file,
                             size_t files, size_t views, const AblationOptions& options, nlohmann::json& summary) {
  const size_t grid_size = views;
  std::ostringstream md;
  md << "# Propagation ablation (SVG360 §3.2, Table 4)\n\n"
     << "Generated by `svg360 ablation` on " << Today() << ", " << Machine() << ": " << files
     << " SVGs, " << grid_size << " views at " << options.size << " px. Regenerate with\n"
     << "`make ablation` (`build/svg360 ablation ../shared/data/dev" << (options.svg_metrics ? " --svg-metrics" : "")
     << "`).\n\n"
     << "Ground truth: our own lifted asset renders the part id of every pixel. Each mode sees only the\n"
     << "views' colours and cameras, view 0's key frame (the input's parts) and the input's layers; its ids\n"
     << "are scored against the rendered ones under one global assignment of predicted to true ids for the\n"
     << "whole family (each predicted id maps to the true id it overlaps most).\n\n"
     << "Reads: **geometric** also sees each view's rendered depth; **hull** sees no depth and carves it\n"
     << "from the silhouettes and cameras (visual hull, 256^3 voxels); **appearance** sees colours only\n"
     << "(superpixel keys; no depth anywhere, residual discovery included). `tracking` is the same read\n"
     << "with the memory of the previous views in grid order; the key view stays in every memory of the\n"
     << "geometric and hull reads, as SAM2 keeps its prompted frame.\n\n"
     << "- **mIoU**: per true part, IoU summed over the family, mean over parts.\n"
     << "- **view mIoU**: per view the mean IoU of the true parts present (a sliver counts as much as a\n"
     << "  whole part), mean over views. Stricter.\n"
     << "- **consistency**: share of foreground pixels whose id is the true id under the global assignment.\n"
     << "- **seconds**: wall time of the propagation alone (render excluded), " << std::thread::hardware_concurrency()
     << " threads.\n\n";
  md << "| mode | mIoU median | mIoU mean | mIoU min | view mIoU mean | consistency mean | consistency min | "
        "new parts (median) | seconds median | seconds max |";
  if (options.svg_metrics) md << " RMSE_path | ΔN_color,nbr | ΔE00 drift nbr | paths/view |";
  md << "\n|---|---|---|---|---|---|---|---|---|---|";
  if (options.svg_metrics) md << "---|---|---|---|";
  md << "\n";
  for (const ModeSpec& m : modes) {
    auto& st = stats[m.name];
    md << "| " << m.name << " | " << Fixed(Median(st["mean_iou"])) << " | " << Fixed(Mean(st["mean_iou"])) << " | "
       << Fixed(Min(st["mean_iou"])) << " | " << Fixed(Mean(st["mean_view_iou"])) << " | "
       << Fixed(Mean(st["label_consistency"])) << " | " << Fixed(Min(st["label_consistency"])) << " | "
       << Fixed(Median(st["discovered_parts"]), 0) << " | " << Fixed(Median(st["seconds"]), 2) << " | "
       << Fixed(Max(st["seconds"]), 2) << " |";
    if (options.svg_metrics)
      md << " " << Fixed(Mean(st["rmse_path"]), 2) << " | " << Fixed(Mean(st["delta_n_color_nbr"]), 2) << " | "
         << Fixed(Mean(st["delta_e2000_drift_nbr"]), 2) << " | " << Fixed(Mean(st["paths_per_view"]), 1) << " |";
    md << "\n";
    nlohmann::json s = nlohmann::json::object();
    for (const auto& [figure, values] : st) s[figure] = {{"median", Median(values)}, {"mean", Mean(values)}, {"min", Min(values)}, {"max", Max(values)}};
    summary[m.name] = s;
  }
  md << "\n## Per SVG (mIoU / consistency)\n\n| SVG | parts |";
  for (const ModeSpec& m : modes) md << " " << m.name << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < modes.size(); ++i) md << "---|";
  md << "\n";
  for (const nlohmann::json& row : per_file) {
    md << "| " << row["file"].get<std::string>() << " | " << row["parts"].get<int>() << " |";
    for (const ModeSpec& m : modes)
      md << " " << Fixed(row[m.name]["mean_iou"].get<double>()) << " / " << Fixed(row[m.name]["label_consistency"].get<double>()) << " |";
    md << "\n";
  }
  md << "\nDINOv2 and DreamSim scores (the paper's Table 4 also has them) need model weights that cannot be\n"
        "downloaded here; they are not computed, and nothing stands in for them under their names.\n";
  return md.str();
}

}  // namespace

void AblationOptions::Check() const {
  CheckOption(size >= 16 && size <= 8192, "--size", "must be 16 to 8192");
  segment.Check();
}

std::string AblationModeNames() {
  std::string names;
  for (const ModeSpec& m : AllModes()) names += (names.empty() ? "" : " ") + m.name;
  return names;
}

BenchReport RunAblation(const std::vector<fs::path>& files, const AblationOptions& options) {
  options.Check();
  ThreadScope threads(options.threads);
  std::vector<ModeSpec> modes;
  for (const ModeSpec& m : AllModes())
    if (options.modes.empty() || std::count(options.modes.begin(), options.modes.end(), m.name)) modes.push_back(m);
  if (modes.empty()) throw InputError("--modes: none of the given modes exists");
  const size_t views = ParseGrid(options.grid).size();
  nlohmann::json per_file = nlohmann::json::array();
  ModeStats stats;
  for (const fs::path& file : files) per_file.push_back(AblateFile(file, modes, options, stats));
  nlohmann::json summary = nlohmann::json::object();
  BenchReport report;
  report.markdown = AblationMarkdown(modes, stats, per_file, files.size(), views, options, summary);
  const nlohmann::json results = {{"date", Today()}, {"machine", Machine()}, {"size", options.size}, {"views", views},
                                  {"summary", summary}, {"files", per_file}};
  report.json = results.dump(2) + "\n";
  return report;
}

}  // namespace svg360
