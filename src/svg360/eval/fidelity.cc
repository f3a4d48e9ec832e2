#include "svg360/eval/fidelity.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "svg360/eval/metrics.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/util/error.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

// "dev", "x.svg" -> set "dev", name "x"; a gt3d case's ".../gt3d/animal-deer/input.svg" -> "gt3d", "animal-deer".
void NameRow(const fs::path& file, FidelityRow& row) {
  const fs::path folder = file.parent_path();
  if (file.filename() == "input.svg") {
    row.set = folder.parent_path().filename().string();
    row.name = folder.filename().string();
  } else {
    row.set = folder.filename().string();
    row.name = file.stem().string();
  }
}

// The family's own figures: view 0 against the input, the fewest parts a view shows, and the
// share of view 0's parts its neighbours keep.
void MeasureFamily(const fs::path& folder, FidelityRow& row) {
  const nlohmann::json metrics = EvaluateFamily(folder);
  const nlohmann::json& front = metrics.at("front");
  row.alpha_iou = front.at("alpha_iou").get<double>();
  row.delta_e = front.at("mean_delta_e2000_foreground").get<double>();
  row.neighbour_parts = metrics.at("part_consistency_view0_nbr").value("min", 1.0);
  std::ifstream in(folder / "manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(in);
  row.min_parts = INT32_MAX;
  for (const auto& v : manifest.at("views")) row.min_parts = std::min<int>(row.min_parts, int(v.at("parts_visible").size()));
}

FidelityRow RunOne(const fs::path& file, const FidelityOptions& options, const fs::path& scratch) {
  FidelityRow row;
  NameRow(file, row);
  const fs::path out = scratch / "family";
  RunOptions run = options.run;
  run.output.force = true;
  try {
    RunPipeline(file, out, run);
  } catch (const InputError& e) {
    row.refused = true;
    row.message = e.what();
    row.pass = true;
    return row;
  } catch (const std::exception& e) {  // an internal error fails this drawing, not the sweep
    row.message = std::string("internal error: ") + e.what();
    return row;
  }
  MeasureFamily(out, row);
  row.pass = row.alpha_iou >= options.min_alpha_iou && row.delta_e <= options.max_delta_e && row.min_parts >= 1 &&
             row.neighbour_parts >= 1.0;
  return row;
}

std::string Verdict(const FidelityRow& r) {
  if (r.refused) return "refused";
  if (!r.message.empty()) return "**" + r.message + "**";
  if (r.pass) return r.known_failure.empty() ? "pass" : "**passes (listed as failing)**";
  return r.known_failure.empty() ? "**FAIL**" : "fail (known: " + r.known_failure + ")";
}

std::string Markdown(const std::vector<FidelityRow>& rows, const FidelityOptions& options) {
  std::ostringstream md;
  md << "| set | drawings | pass | refused | view 0 alpha IoU median (min) | mean ΔE00 median (max) | views without a part |\n"
        "|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<const FidelityRow*>> sets;
  for (const FidelityRow& r : rows) sets[r.set].push_back(&r);
  for (const auto& [set, members] : sets) {
    std::vector<double> iou, de;
    int pass = 0, refused = 0, empty = 0;
    for (const FidelityRow* r : members) {
      pass += r->pass && !r->refused;
      refused += r->refused;
      if (r->refused) continue;
      iou.push_back(r->alpha_iou);
      de.push_back(r->delta_e);
      empty += r->min_parts < 1;
    }
    md << "| " << set << " | " << members.size() << " | " << pass << " | " << refused << " | " << Fixed(Median(iou), 4) << " ("
       << Fixed(Min(iou), 4) << ") | " << Fixed(Median(de), 2) << " (" << Fixed(Max(de), 2) << ") | " << empty << " |\n";
  }
  md << "\nA drawing passes when view 0's alpha IoU is at least " << Fixed(options.min_alpha_iou, 2)
     << ", its mean ΔE00 over the input's foreground at most " << Fixed(options.max_delta_e, 2)
     << ", every view shows a part and view 0's neighbours keep all of its parts.\n\n"
        "| set | drawing | view 0 alpha IoU | mean ΔE00 | fewest parts in a view | view 0's parts kept next door | verdict |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const FidelityRow& r : rows) {
    if (r.refused) {
      md << "| " << r.set << " | " << r.name << " | – | – | – | – | refused: " << r.message << " |\n";
      continue;
    }
    md << "| " << r.set << " | " << r.name << " | " << Fixed(r.alpha_iou, 4) << " | " << Fixed(r.delta_e, 2) << " | "
       << r.min_parts << " | " << Fixed(r.neighbour_parts, 2) << " | " << Verdict(r) << " |\n";
  }
  return md.str();
}

nlohmann::json Json(const std::vector<FidelityRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const FidelityRow& r : rows) {
    out.push_back({{"set", r.set}, {"name", r.name}, {"refused", r.refused}, {"message", r.message},
                   {"alpha_iou", r.alpha_iou}, {"mean_delta_e2000", r.delta_e}, {"min_parts", r.min_parts},
                   {"view0_parts_kept_nbr", r.neighbour_parts}, {"pass", r.pass}, {"known_failure", r.known_failure}});
  }
  return out;
}

}  // namespace

void FidelityOptions::Check() const {
  run.Check();
  CheckOption(min_alpha_iou >= 0 && min_alpha_iou <= 1, "--min-iou", "must be 0 to 1");
  CheckOption(max_delta_e >= 0, "--max-delta-e", "must be at least 0");
}

std::map<std::string, std::string> ReadKnownFailures(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot read the known failures");
  std::map<std::string, std::string> known;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t tab = line.find('\t');
    if (tab == std::string::npos || tab == 0) throw InputError(path.string() + ": expected NAME<TAB>why, got '" + line + "'");
    known[line.substr(0, tab)] = line.substr(tab + 1);
  }
  return known;
}

FidelityResult RunFidelity(const std::vector<fs::path>& files, const FidelityOptions& options) {
  options.Check();
  ThreadScope threads(options.run.threads);
  std::string pattern = (fs::temp_directory_path() / "svg360-fidelity-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder for svg360 fidelity");
  const fs::path scratch = pattern;
  FidelityResult result;
  try {
    for (size_t i = 0; i < files.size(); ++i) {
      FidelityRow row = RunOne(files[i], options, scratch);
      if (auto it = options.known_failures.find(row.name); it != options.known_failures.end()) row.known_failure = it->second;
      result.unexpected += row.pass == !row.known_failure.empty();
      spdlog::info("fidelity {}/{}: {}/{}: {}", i + 1, files.size(), row.set, row.name,
                   row.refused ? "refused: " + row.message
                               : "IoU " + Fixed(row.alpha_iou, 4) + ", dE00 " + Fixed(row.delta_e, 2) + ", " + Verdict(row));
      result.rows.push_back(std::move(row));
    }
  } catch (...) {
    fs::remove_all(scratch);
    throw;
  }
  fs::remove_all(scratch);
  result.report.markdown = Markdown(result.rows, options);
  result.report.json = Json(result.rows).dump(2) + "\n";
  return result;
}

}  // namespace svg360
