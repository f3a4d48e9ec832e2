// `svg360 ablation`: the propagation modes of SVG360 §3.2 measured against ground truth. Our own
// lifted assets know the part id of every rendered pixel; each mode gets the views without
// them (colours, depth, cameras) and its propagated ids are scored against them. Optionally
// (--svg-metrics) every mode also runs the whole pipeline and the family metrics of `eval` are
// taken on its SVGs. Writes a Markdown report and a JSON file; prints the table.
#include <spdlog/spdlog.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "svg360/eval/metrics.h"
#include "svg360/exe/commands.h"
#include "svg360/exe/report.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include <cstdlib>

namespace fs = std::filesystem;

namespace svg360::cli {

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

}  // namespace

Action AddAblationCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    int size = 512;
    std::string grid = "default", report = "docs/ablation.md", json = "bench/ablation.json";
    std::vector<std::string> modes;
    bool svg_metrics = false;
    SegmentOptions segment;
    std::string depth_model = "object";
  };
  auto state = std::make_shared<State>();
  cmd.add_option("inputs", state->inputs, "SVG files or folders of them")->required();
  cmd.add_option("--size", state->size, "view side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->grid, "views (as for run)")->capture_default_str();
  cmd.add_option("--report", state->report, "Markdown report to write")->capture_default_str();
  cmd.add_option("--json", state->json, "JSON results to write")->capture_default_str();
  cmd.add_option("--modes", state->modes,
                 "modes to run (default all): spatial/geometric spatial/appearance spatial/hull tracking/geometric "
                 "tracking/appearance auto none");
  cmd.add_option("--depth-tolerance", state->segment.depth_tolerance_px, "geometric read: depth agreement in pixels")
      ->capture_default_str();
  cmd.add_option("--depth-step", state->segment.depth_step_px, "residuals: depth jump between surfaces in pixels")
      ->capture_default_str();
  cmd.add_option("--color-tolerance", state->segment.color_tolerance, "geometric read: colour agreement (CIELAB)")
      ->capture_default_str();
  cmd.add_option("--memory-views", state->segment.memory_views, "memory views per target (k)")->capture_default_str();
  cmd.add_option("--memory-radius", state->segment.memory_radius_deg, "memory radius (tau, degrees)")->capture_default_str();
  cmd.add_option("--depth-model", state->depth_model, "the lift's depth model: object | parts")->capture_default_str();
  cmd.add_flag("--svg-metrics", state->svg_metrics, "also run the whole pipeline per mode and take eval's metrics");
  return [state, &global]() {
    ThreadScope threads(global.threads);
    const std::vector<fs::path> files = CollectSvgFiles(state->inputs, "ablation");
    std::vector<ModeSpec> modes;
    for (const ModeSpec& m : AllModes())
      if (state->modes.empty() || std::count(state->modes.begin(), state->modes.end(), m.name)) modes.push_back(m);
    if (modes.empty()) throw InputError("--modes: none of the given modes exists");
    const std::vector<ViewAngle> grid = ParseGrid(state->grid);

    nlohmann::json per_file = nlohmann::json::array();
    std::map<std::string, std::map<std::string, std::vector<double>>> stats;  // mode -> figure -> per file
    for (const fs::path& file : files) {
      spdlog::info("ablation: {}", file.filename().string());
      InputOptions input;
      input.size = state->size;
      const Drawing drawing = LoadDrawing(file, input);
      InflateOptions lift;
      lift.depth_model = ValueNamed(kDepthModelNames, state->depth_model, "--depth-model");
      Asset3D asset = InflateDrawing(drawing, lift);
      FitFrame(asset, FrameMode::kFit);
      RenderOptions render;
      render.keep_samples = false;
      const std::vector<ViewRender> renders = RenderViews(asset, grid, render);
      const std::vector<SegmentView> views = SegmentViewsFor(asset, renders);
      std::vector<cv::Mat> truth;
      for (const ViewRender& r : renders) truth.push_back(r.labels);
      nlohmann::json row = {{"file", file.filename().string()}, {"parts", drawing.parts.size()}};
      for (const ModeSpec& m : modes) {
        SegmentOptions options = state->segment;
        options.mode = m.mode;
        options.read = m.read;
        const KeyFrame key = KeyFrameFor(drawing, asset, renders[0].rgba, options);
        const auto start = std::chrono::steady_clock::now();
        const FamilySegmentation s = SegmentFamily(views, key.labels, key.parts, options, key.layers);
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
        if (state->svg_metrics) {
          RunOptions run;
          run.input.size = state->size;
          run.grid = state->grid;
          run.segment = options;
          run.lift = lift;
          run.threads = global.threads;
          std::string pattern = (fs::temp_directory_path() / "svg360-ablation-XXXXXX").string();
          if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder");
          const fs::path out = pattern;
          RunPipeline(file, out / "family", run);
          const nlohmann::json metrics = EvaluateFamily(out / "family");
          fs::remove_all(out);
          const double rmse = metrics["rmse_path"]["spread_around_family_mean"].get<double>();
          const double dn = metrics["delta_n_color_nbr"]["mean"].is_null() ? 0 : metrics["delta_n_color_nbr"]["mean"].get<double>();
          const double de = metrics["delta_e2000_palette_drift_nbr"]["mean"].is_null()
                                ? 0 : metrics["delta_e2000_palette_drift_nbr"]["mean"].get<double>();
          const double paths = metrics["rmse_path"]["mean_paths_per_view"].get<double>();
          j["svg"] = {{"rmse_path", rmse}, {"delta_n_color_nbr", dn}, {"delta_e2000_drift_nbr", de}, {"paths_per_view", paths}};
          st["rmse_path"].push_back(rmse);
          st["delta_n_color_nbr"].push_back(dn);
          st["delta_e2000_drift_nbr"].push_back(de);
          st["paths_per_view"].push_back(paths);
        }
        row[m.name] = j;
        spdlog::info("  {:<20} mIoU {:.3f}  view mIoU {:.3f}  consistency {:.3f}  {:.2f} s", m.name, score.mean_iou,
                     score.mean_view_iou, score.label_consistency, seconds);
      }
      per_file.push_back(row);
    }

    // The report.
    std::ostringstream md;
    md << "# Propagation ablation (SVG360 §3.2, Table 4)\n\n"
       << "Generated by `svg360 ablation` on " << Today() << ", " << Machine() << ": " << files.size()
       << " SVGs, " << grid.size() << " views at " << state->size << " px. Regenerate with\n"
       << "`make ablation` (`build/svg360 ablation ../shared/data/dev" << (state->svg_metrics ? " --svg-metrics" : "")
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
    if (state->svg_metrics) md << " RMSE_path | ΔN_color,nbr | ΔE00 drift nbr | paths/view |";
    md << "\n|---|---|---|---|---|---|---|---|---|---|";
    if (state->svg_metrics) md << "---|---|---|---|";
    md << "\n";
    nlohmann::json summary = nlohmann::json::object();
    for (const ModeSpec& m : modes) {
      auto& st = stats[m.name];
      md << "| " << m.name << " | " << Fixed(Median(st["mean_iou"])) << " | " << Fixed(Mean(st["mean_iou"])) << " | "
         << Fixed(Min(st["mean_iou"])) << " | " << Fixed(Mean(st["mean_view_iou"])) << " | "
         << Fixed(Mean(st["label_consistency"])) << " | " << Fixed(Min(st["label_consistency"])) << " | "
         << Fixed(Median(st["discovered_parts"]), 0) << " | " << Fixed(Median(st["seconds"]), 2) << " | "
         << Fixed(Max(st["seconds"]), 2) << " |";
      if (state->svg_metrics)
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
    const nlohmann::json results = {{"date", Today()}, {"machine", Machine()}, {"size", state->size}, {"views", grid.size()},
                                    {"summary", summary}, {"files", per_file}};
    WriteReportFile(state->json, results.dump(2) + "\n");
    WriteReportFile(state->report, md.str());
    std::cout << md.str();
    return 0;
  };
}

}  // namespace svg360::cli
