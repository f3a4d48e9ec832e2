// `svg360 bench-3d`'s work (bench3d.h): the lift judged against real 3D (issue 16). Every model folder of
// ../shared/data/gt3d holds a drawing (input.svg), its true views at the default cameras
// (views/NNN.png, gt.json) and the model itself (model.glb). Each row of the benchmark lifts the
// drawing its own way, renders every camera at the truth's scale (--frame input) and scores each
// view against the truth (ScoreNovelView: silhouette IoU and colour agreement after the best small
// translation). Rows: the default lift, each --shape, the flat card (the drawing as a plane) and
// the oracle (the true model through our own renderer: the ceiling, and a check of the scorer).
// Writes a Markdown report with per-model sheets (true views above ours) and a JSON file.
#include "svg360/eval/bench3d.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "svg360/pipeline/pipeline.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

// The yaw a corpus case's drawing was seen from (gt.json "drawing_yaw"; 0 for gt3d's and when
// unreadable: ReadTruthModel reports a bad gt.json).
double CaseDrawingYaw(const fs::path& dir) {
  std::ifstream in(dir / "gt.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("drawing_yaw") && j["drawing_yaw"].is_number() ? j["drawing_yaw"].get<double>() : 0.0;
}

// One way of lifting the drawing: a name and what it changes in the run's options.
struct LiftRow {
  std::string name, what;
  std::function<void(RunOptions&, const fs::path& model_dir)> apply;
  bool only_when_named = false;  // left out of "all rows" (it equals another row on gt3d)
};

const std::vector<LiftRow>& AllRows() {
  static const std::vector<LiftRow> rows = {
      {"default", "the built-in lift with default options (depth model object, --shape auto)",
       [](RunOptions&, const fs::path&) {}},
      {"no-depth-prior", "--no-depth-prior: the default without the depth fitted on the corpus' train packs",
       [](RunOptions& o, const fs::path&) { o.lift.depth_prior = false; }},
      {"parts", "--depth-model parts: each body inflated on its own, --shape auto (the default before issue 16)",
       [](RunOptions& o, const fs::path&) { o.lift.depth_model = DepthModel::kParts; }},
      {"inflate", "--shape inflate", [](RunOptions& o, const fs::path&) { o.lift.shape = ShapePrior::kInflate; }},
      {"round", "--shape round", [](RunOptions& o, const fs::path&) { o.lift.shape = ShapePrior::kRound; }},
      {"revolve", "--shape revolve", [](RunOptions& o, const fs::path&) { o.lift.shape = ShapePrior::kRevolve; }},
      {"extrude", "--shape extrude (a box)", [](RunOptions& o, const fs::path&) { o.lift.shape = ShapePrior::kExtrude; }},
      {"card", "the flat card: the drawing as one plane (--shape extrude --box-depth 0.002 --profile-box-depth 0.002 --bevel 0)",
       [](RunOptions& o, const fs::path&) {
         o.lift.shape = ShapePrior::kExtrude;
         o.lift.box_depth = 0.002;
         o.lift.profile_box_depth = 0.002;
         o.lift.bevel = 0;
         o.lift.profile_box_bevel = 0;
       }},
      {"told-yaw", "--drawing-yaw Y: the default told the yaw the case's drawing was seen from (three-quarter cases)",
       [](RunOptions& o, const fs::path& dir) { o.lift.drawing_yaw = CaseDrawingYaw(dir); }, true},
      {"oracle", "--lifter mesh:model.glb --drawing-yaw Y (the true model, aligned as any import; Y the case's drawing yaw)",
       [](RunOptions& o, const fs::path& dir) {
         o.lifter = "mesh:" + (dir / "model.glb").string();
         o.import.drawing_yaw = CaseDrawingYaw(dir);
       }},
  };
  return rows;
}

// Row "depth:S": the default lift without its fitted depth prior and with --depth-scale S (how
// deep the lift should have been, per model: what scripts/fit-depth-prior.py fits on).
std::optional<LiftRow> DepthScaleRow(const std::string& name) {
  if (name.rfind("depth:", 0) != 0) return std::nullopt;
  double scale = 0;
  try {
    size_t used = 0;
    scale = std::stod(name.substr(6), &used);
    if (used != name.size() - 6) scale = 0;
  } catch (const std::exception&) {
  }
  if (!(scale > 0 && scale <= 8)) throw InputError("--rows " + name + ": depth:S needs S in (0, 8]");
  return LiftRow{name, "--no-depth-prior --depth-scale " + name.substr(6), [scale](RunOptions& o, const fs::path&) {
                   o.lift.depth_prior = false;
                   o.lift.depth_scale *= scale;
                 }};
}

// One ground-truth model: its folder, id, category and true views.
struct TruthModel {
  fs::path dir;
  std::string id, category;
  std::string pack, split;  // corpus cases (svg360 corpus); empty for gt3d's
  std::vector<ViewAngle> views;
  std::vector<fs::path> view_files;
  int size = 512;
};

TruthModel ReadTruthModel(const fs::path& dir) {
  const fs::path gt = dir / "gt.json";
  std::ifstream in(gt);
  if (!in) throw InputError(gt.string() + ": cannot read (a bench-3d model folder needs gt.json)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(gt.string() + ": not JSON (" + e.what() + ")");
  }
  TruthModel m;
  m.dir = dir;
  m.id = j.value("id", dir.filename().string());
  m.category = j.value("category", std::string("uncategorised"));
  m.pack = j.value("pack", std::string());
  m.split = j.value("split", std::string());
  m.size = j.value("size", 512);
  if (!j.contains("views") || !j["views"].is_array() || j["views"].empty())
    throw InputError(gt.string() + ": no views list");
  for (const nlohmann::json& v : j["views"]) {
    if (!v.contains("yaw") || !v.contains("pitch") || !v.contains("file"))
      throw InputError(gt.string() + ": a view lacks yaw, pitch or file");
    m.views.push_back({v["yaw"].get<double>(), v["pitch"].get<double>()});
    m.view_files.push_back(dir / v["file"].get<std::string>());
  }
  if (m.views[0].yaw != 0 || m.views[0].pitch != 0) throw InputError(gt.string() + ": view 0 must be the input view (0, 0)");
  return m;
}


// Index of the view (yaw, pitch) in `views`, or -1.
int FindView(const std::vector<ViewAngle>& views, double yaw, double pitch) {
  for (size_t i = 0; i < views.size(); ++i)
    if (std::abs(views[i].yaw - yaw) < 1e-6 && std::abs(views[i].pitch - pitch) < 1e-6) return int(i);
  return -1;
}

// Per-view scores of one row on one model, and their means over views 1.. (view 0 apart).
struct RowResult {
  std::vector<NovelViewScore> scores;  // per view; view 0 scored too, but left out of the means
  std::vector<cv::Mat> renders;        // the sheet's views (RGBA), in SheetViews() order
  double seconds = 0;
  std::string error;
  std::string shape, shape_reason;  // the built-in lift's prior and why (empty for imports)
  double depth_prior = 1;           // the fitted depth factor it got
  nlohmann::json cues;              // the shape cues the prior was chosen from
  double MeanOver(const std::vector<ViewAngle>& views, bool color, std::optional<ViewBucket> bucket) const {
    double sum = 0;
    int n = 0;
    for (size_t i = 1; i < scores.size(); ++i) {
      if (bucket && BucketOf(views[i]) != *bucket) continue;
      sum += color ? scores[i].color : scores[i].iou;
      ++n;
    }
    return n ? sum / n : 0;
  }
  // Median width ratio (ours / truth) at yaw 90 and 270, pitch 0.
  double SideWidthRatio(const std::vector<ViewAngle>& views) const {
    std::vector<double> r;
    for (size_t i = 1; i < scores.size(); ++i)
      if (BucketOf(views[i]) == ViewBucket::kSide) r.push_back(scores[i].width_ratio);
    return Median(r);
  }
};

// The sheet's cameras: the key views.
const std::vector<std::pair<std::string, ViewAngle>>& SheetViews() {
  static const std::vector<std::pair<std::string, ViewAngle>> v = {
      {"yaw 0", {0, 0}}, {"yaw 45", {45, 0}}, {"yaw 90", {90, 0}}, {"yaw 180", {180, 0}}, {"45/45", {45, 45}}, {"top", {0, 90}}};
  return v;
}

RowResult RunRow(const TruthModel& model, const LiftRow& row, const RunOptions& base, const std::vector<cv::Mat>& truth,
                 const NovelViewScoreOptions& score_options) {
  RowResult result;
  RunOptions options = base;
  options.input.size = model.size;
  options.frame = FrameMode::kInput;
  options.grid = GridSpec(model.views);
  row.apply(options, model.dir);
  const auto start = std::chrono::steady_clock::now();
  try {
    StageResults r = RunLiftAndRender(model.dir / "input.svg", options);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r.lifter.kind == LifterKind::kInflate) {
      result.shape = ToString(r.lift_report.shape);
      result.shape_reason = r.lift_report.shape_reason;
      result.depth_prior = r.lift_report.depth_prior.factor;
      result.cues = r.lift_report.cues.ToJson();
    }
    result.scores.resize(r.renders.size());
    tbb::parallel_for(size_t(0), r.renders.size(), [&](size_t i) {
      result.scores[i] = ScoreNovelView(truth[i], r.renders[i].rgba, score_options);
    });
    for (const auto& [caption, view] : SheetViews()) {
      const int i = FindView(model.views, view.yaw, view.pitch);
      result.renders.push_back(i >= 0 ? r.renders[i].rgba : cv::Mat());
    }
  } catch (const InputError& e) {
    result.error = e.what();
    spdlog::warn("bench-3d: {} {}: {}", model.id, row.name, result.error);
  }
  return result;
}

// True views above each row's views, at the sheet's cameras.
cv::Mat ModelSheet(const TruthModel& model, const std::vector<cv::Mat>& truth, const std::vector<std::string>& row_names,
                   const std::map<std::string, RowResult>& results) {
  std::vector<cv::Mat> images;
  std::vector<std::string> captions;
  const cv::Mat blank(model.size, model.size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  for (const auto& [caption, view] : SheetViews()) {
    const int i = FindView(model.views, view.yaw, view.pitch);
    images.push_back(i >= 0 ? truth[i] : blank);
    captions.push_back("true " + caption);
  }
  for (const std::string& name : row_names) {
    const RowResult& r = results.at(name);
    for (size_t k = 0; k < SheetViews().size(); ++k) {
      images.push_back(k < r.renders.size() && !r.renders[k].empty() ? r.renders[k] : blank);
      captions.push_back(name + " " + SheetViews()[k].first);
    }
  }
  return ContactSheet(images, captions, 160, int(SheetViews().size()));
}

std::string Pair(double a, double b) { return Fixed(a) + " / " + Fixed(b); }


// Per row: figure -> per model values; per row and category: per model values.
struct Figures {
  std::map<std::string, std::vector<double>> all;
  std::map<std::string, std::map<std::string, std::vector<double>>> by_category;  // category -> "iou"/"color"
  // Corpus cases: per split (train / validation) and per pack, likewise.
  std::map<std::string, std::map<std::string, std::vector<double>>> by_split, by_pack;
};

// What the models gave, for the report: figures per row, each model's JSON and table line, the sheets.
struct Bench3dResults {
  std::vector<LiftRow> rows;
  std::vector<std::string> sheet_rows;
  std::map<std::string, Figures> figures;
  nlohmann::json per_model = nlohmann::json::array();
  std::vector<std::string> model_lines;
  std::vector<std::pair<std::string, fs::path>> sheets;
};

// Row `row` on one model: its scores, into the model's JSON, the row's figures and the model's
// table line.
void RecordRow(const TruthModel& model, const LiftRow& row, const RowResult& r, nlohmann::json& rj, Figures& f,
               std::string& line) {
  if (!r.error.empty()) {
    rj = {{"error", r.error}};
    line += " failed |";
  } else {
    const double iou = r.MeanOver(model.views, false, {}), color = r.MeanOver(model.views, true, {});
    rj = {{"iou", iou}, {"color", color}, {"seconds", r.seconds}, {"side_width_ratio", r.SideWidthRatio(model.views)}};
    if (!r.shape.empty()) rj["lift"] = {{"shape", r.shape}, {"shape_reason", r.shape_reason}, {"depth_prior", r.depth_prior}, {"cues", r.cues}};
    f.all["iou"].push_back(iou);
    f.all["color"].push_back(color);
    f.all["side_width_ratio"].push_back(r.SideWidthRatio(model.views));
    f.all["seconds"].push_back(r.seconds);
    f.all["view0_iou"].push_back(r.scores[0].iou);
    for (ViewBucket b : ReportedBuckets()) {
      f.all[ToString(b) + " iou"].push_back(r.MeanOver(model.views, false, b));
      f.all[ToString(b) + " color"].push_back(r.MeanOver(model.views, true, b));
      rj["buckets"][ToString(b)] = {{"iou", r.MeanOver(model.views, false, b)}, {"color", r.MeanOver(model.views, true, b)}};
    }
    f.by_category[model.category]["iou"].push_back(iou);
    f.by_category[model.category]["color"].push_back(color);
    if (!model.pack.empty()) {
      for (auto* group : {&f.by_split[model.split], &f.by_pack[model.pack]}) {
        (*group)["iou"].push_back(iou);
        (*group)["color"].push_back(color);
        for (ViewBucket b : ReportedBuckets()) (*group)[ToString(b) + " iou"].push_back(r.MeanOver(model.views, false, b));
      }
    }
    // Per view, one compact row (fields in the file's "view_fields").
    auto round4 = [](double v) { return std::round(v * 1e4) / 1e4; };
    for (size_t i = 0; i < r.scores.size(); ++i)
      rj["views"].push_back({i, round4(r.scores[i].iou), round4(r.scores[i].color), r.scores[i].shift.x,
                             r.scores[i].shift.y, round4(r.scores[i].width_ratio), round4(r.scores[i].height_ratio)});
    line += " " + Pair(iou, color) + " |";
    spdlog::info("  {:<8} IoU {:.3f} colour {:.3f} side width x{:.2f} ({:.1f} s)", row.name, iou, color,
                 r.SideWidthRatio(model.views), r.seconds);
  }
}

// Every row on one model: its JSON, its table line and (with sheets) its sheet.
void RunModel(const fs::path& dir, const Bench3dOptions& options, const RunOptions& base, Bench3dResults& res) {
  const TruthModel model = ReadTruthModel(dir);
  spdlog::info("bench-3d: {} ({})", model.id, model.category);
  std::vector<cv::Mat> truth;
  for (const fs::path& f : model.view_files) truth.push_back(ReadPngRgba(f));
  nlohmann::json mj = {{"id", model.id}, {"category", model.category}};
  if (!model.pack.empty()) mj["pack"] = model.pack, mj["split"] = model.split;
  std::map<std::string, RowResult> results;
  std::string line = "| " + model.id + " | " + model.category + " |";
  for (const LiftRow& row : res.rows) {
    RowResult r = RunRow(model, row, base, truth, options.score);
    nlohmann::json rj;
    RecordRow(model, row, r, rj, res.figures[row.name], line);
    mj[row.name] = rj;
    results[row.name] = std::move(r);
  }
  res.model_lines.push_back(line);
  res.per_model.push_back(mj);
  if (!options.sheets.empty() && !res.sheet_rows.empty()) {
    const fs::path sheet = options.sheets / (model.id + ".png");
    fs::create_directories(sheet.parent_path());
    WritePng(sheet, ModelSheet(model, truth, res.sheet_rows, results));
    res.sheets.push_back({model.id, sheet});
  }
}

// A table of one grouping (the corpus' splits or packs): per group, models and each row's IoU /
// colour (and the side and top/bottom IoU of the first row); into `summary` too.
void GroupTable(std::ostringstream& md, Bench3dResults& res, const std::string& title,
                std::map<std::string, std::map<std::string, std::vector<double>>> Figures::*group, nlohmann::json& summary) {
  std::map<std::string, size_t> count;
  for (const LiftRow& r : res.rows)
    for (const auto& [name, values] : res.figures[r.name].*group) count[name] = std::max(count[name], values.at("iou").size());
  if (count.empty()) return;
  md << "\n## Per " << title << " (IoU / colour)\n\n| " << title << " | models |";
  for (const LiftRow& r : res.rows) md << " " << r.name << " |";
  md << " " << res.rows[0].name << " side IoU | " << res.rows[0].name << " top/bottom IoU |\n|---|---|";
  for (size_t i = 0; i < res.rows.size() + 2; ++i) md << "---|";
  md << "\n";
  for (const auto& [name, n] : count) {
    md << "| " << name << " | " << n << " |";
    for (const LiftRow& r : res.rows) {
      const auto& by = res.figures[r.name].*group;
      const auto it = by.find(name);
      md << " " << (it == by.end() ? std::string("-") : Pair(Mean(it->second.at("iou")), Mean(it->second.at("color")))) << " |";
      if (it != by.end())
        summary[r.name][title][name] = {{"iou", Mean(it->second.at("iou"))}, {"color", Mean(it->second.at("color"))}, {"models", n}};
    }
    const auto& first = res.figures[res.rows[0].name].*group;
    const auto it = first.find(name);
    for (const ViewBucket bucket : {ViewBucket::kSide, ViewBucket::kTopBottom}) {
      const std::string key = ToString(bucket) + " iou";
      md << " " << (it != first.end() && it->second.count(key) ? Fixed(Mean(it->second.at(key))) : std::string("-")) << " |";
    }
    md << "\n";
  }
}

// The Markdown report; fills `summary` (per row: each figure's mean, median and min, and the
// categories).
// (`res.figures` is read through operator[], as every row has its entry.)
std::string Bench3dMarkdown(Bench3dResults& res, size_t models, const Bench3dOptions& options, nlohmann::json& summary) {
  std::ostringstream md;
  md << "# Novel views against real 3D (`svg360 bench-3d`)\n\n"
     << "Generated by `svg360 bench-3d` on " << Today() << ", " << Machine() << ": " << models
     << " models. Regenerate with `make bench-3d`.\n\n"
     << "Each model folder holds a drawing of the model (`input.svg`), its true views at the default 51\n"
     << "cameras and the model. Every row lifts the drawing, renders each camera at the truth's scale\n"
     << "(`--frame input`) and scores views 1-50 against the truth: **IoU** of the silhouettes (alpha >= "
     << options.score.alpha_threshold << ")\n"
     << "after the best integer translation within +-" << options.score.max_shift
     << " px (the orbit centre cannot be known from a drawing), and\n"
     << "**colour**: the share of the union of both silhouettes where both are foreground and CIEDE2000 < "
     << Fixed(options.score.delta_e, 0) << ",\n"
     << "after the same translation. Means over views, then over models. Buckets: pitch-0 yaw 45/135/225/315;\n"
     << "yaw 90/270; yaw 180 (silhouettes there are mirror images for any lift, so only colour tells); the\n"
     << "pitch-45 ring; top/bottom. **side width** is the median over models of our silhouette's width over\n"
     << "the truth's at yaw 90/270 (1 = as deep as the object).\n\nRows:\n\n";
  for (const LiftRow& r : res.rows) md << "- **" << r.name << "**: " << r.what << "\n";
  md << "\n| row | IoU | colour |";
  for (ViewBucket b : ReportedBuckets()) md << " " << ToString(b) << " |";
  md << " side width | view 0 IoU | s median |\n|---|---|---|";
  for (size_t i = 0; i < ReportedBuckets().size(); ++i) md << "---|";
  md << "---|---|---|\n";
  for (const LiftRow& row : res.rows) {
    auto& f = res.figures[row.name].all;
    md << "| " << row.name << " | " << Fixed(Mean(f["iou"])) << " | " << Fixed(Mean(f["color"])) << " |";
    for (ViewBucket b : ReportedBuckets())
      md << " " << Pair(Mean(f[ToString(b) + " iou"]), Mean(f[ToString(b) + " color"])) << " |";
    md << " " << Fixed(Median(f["side_width_ratio"]), 2) << " | " << Fixed(Mean(f["view0_iou"])) << " | "
       << Fixed(Median(f["seconds"]), 2) << " |\n";
    nlohmann::json s;
    for (const auto& [name, values] : f) s[name] = {{"mean", Mean(values)}, {"median", Median(values)}, {"min", Min(values)}};
    for (const auto& [category, values] : res.figures[row.name].by_category)
      s["categories"][category] = {{"iou", Mean(values.at("iou"))}, {"color", Mean(values.at("color"))}, {"models", values.at("iou").size()}};
    summary[row.name] = s;
  }
  md << "\nBuckets show IoU / colour.\n\n## Per category (IoU / colour)\n\n| category | models |";
  for (const LiftRow& r : res.rows) md << " " << r.name << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < res.rows.size(); ++i) md << "---|";
  md << "\n";
  std::map<std::string, int> category_count;
  for (const nlohmann::json& m : res.per_model) ++category_count[m["category"].get<std::string>()];
  for (const auto& [category, count] : category_count) {
    md << "| " << category << " | " << count << " |";
    for (const LiftRow& r : res.rows) {
      const auto& by = res.figures[r.name].by_category;
      auto it = by.find(category);
      md << " " << (it == by.end() ? std::string("-") : Pair(Mean(it->second.at("iou")), Mean(it->second.at("color")))) << " |";
    }
    md << "\n";
  }
  GroupTable(md, res, "split", &Figures::by_split, summary);
  GroupTable(md, res, "pack", &Figures::by_pack, summary);
  md << "\n## Per model (IoU / colour)\n\n| model | category |";
  for (const LiftRow& r : res.rows) md << " " << r.name << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < res.rows.size(); ++i) md << "---|";
  md << "\n";
  for (const std::string& l : res.model_lines) md << l << "\n";
  if (!res.sheets.empty()) {
    md << "\n## Sheets: true views (top) above ours\n\nRows under the truth: ";
    for (size_t i = 0; i < res.sheet_rows.size(); ++i) md << (i ? ", " : "") << res.sheet_rows[i];
    md << ". Untranslated, as rendered.\n\n";
    const fs::path report_dir = fs::absolute(options.report.empty() ? fs::path(".") : fs::path(options.report)).parent_path();
    for (const auto& [id, sheet] : res.sheets)
      md << "### " << id << "\n\n![" << id << "](" << fs::relative(fs::absolute(sheet), report_dir).generic_string() << ")\n\n";
  }
  return md.str();
}

// The JSON results: the summary indented, then one line per model (readable diffs at a fraction
// of the size).
std::string Bench3dJson(const Bench3dResults& res, size_t models, const nlohmann::json& summary) {
  const nlohmann::json results = {
      {"date", Today()}, {"machine", Machine()}, {"models", models}, {"summary", summary},
      {"view_fields", {"index", "iou", "color", "shift_x", "shift_y", "width_ratio", "height_ratio"}}};
  // The summary indented, then one line per model: readable diffs at a fraction of the size.
  std::string text = results.dump(1);
  text.erase(text.find_last_of('}'));
  text += ",\n \"per_model\": [\n";
  for (size_t i = 0; i < res.per_model.size(); ++i) text += "  " + res.per_model[i].dump() + (i + 1 < res.per_model.size() ? ",\n" : "\n");
  text += " ]\n}";
  return text + "\n";
}

}  // namespace

void Bench3dOptions::Check() const { score.Check(); }

std::vector<fs::path> CollectModelFolders(const std::vector<std::string>& inputs) {
  std::vector<fs::path> dirs;
  for (const std::string& input : inputs) {
    const fs::path p(input);
    if (fs::exists(p / "gt.json")) {
      dirs.push_back(p);
      continue;
    }
    if (!fs::is_directory(p)) throw InputError(input + ": not a folder of ground-truth models");
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_directory() && fs::exists(e.path() / "gt.json")) found.push_back(e.path());
    if (found.empty()) throw InputError(input + ": holds no model folder (a folder with gt.json)");
    std::sort(found.begin(), found.end());
    dirs.insert(dirs.end(), found.begin(), found.end());
  }
  return dirs;
}

BenchReport RunBench3d(const std::vector<fs::path>& model_dirs, const Bench3dOptions& options) {
  options.Check();
  ThreadScope threads(options.threads);
  Bench3dResults res;
  for (const LiftRow& r : AllRows())
    if (options.rows.empty() ? !r.only_when_named : std::count(options.rows.begin(), options.rows.end(), r.name) > 0)
      res.rows.push_back(r);
  for (const std::string& name : options.rows)
    if (std::optional<LiftRow> r = DepthScaleRow(name)) res.rows.push_back(*r);
  if (res.rows.empty()) throw InputError("--rows: none of the given rows exists");
  for (const std::string& name : options.sheet_rows)
    if (std::any_of(res.rows.begin(), res.rows.end(), [&](const LiftRow& r) { return r.name == name; }))
      res.sheet_rows.push_back(name);
  RunOptions base = options.base;
  base.threads = options.threads;
  for (const fs::path& dir : model_dirs) RunModel(dir, options, base, res);
  nlohmann::json summary = nlohmann::json::object();
  BenchReport report;
  report.markdown = Bench3dMarkdown(res, model_dirs.size(), options, summary);
  report.json = Bench3dJson(res, model_dirs.size(), summary);
  return report;
}

}  // namespace svg360
