// `svg360 bench`'s work (bench_run.h).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "svg360/eval/bench_run.h"
#include "svg360/eval/report.h"
#include "svg360/eval/roundtrip.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/refine/refine.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/vectorize/view_svg.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {


// The round-trip figures of every `roundtrip_every`-th view: the file run again, those views'
// renders kept (the run is deterministic: the same views and paths as the timed one).
nlohmann::json RoundTripFigures(const fs::path& file, const RunOptions& options, int roundtrip_every) {
  std::mutex mutex;
  std::map<size_t, ViewRender> kept;
  ViewStream stream;
  stream.keep_renders = false;
  stream.on_view = [&](size_t i, const StageResults& r) {
    if (i % size_t(roundtrip_every) != 0) return;
    const std::lock_guard<std::mutex> lock(mutex);
    kept[i] = r.renders[i];  // shares the images, which then outlive the stream's release
  };
  const StageResults r = RunStages(file, options, stream);
  double min_iou = 1, weighted = 0, delta = 0, cracks = 0;
  for (const auto& [i, render] : kept) {
    const RoundTrip rt = CompareRoundTrip(WriteViewSvg(r.vectors[i], r.drawing.parts), render, r.drawing.parts);
    min_iou = std::min(min_iou, rt.min_part_iou);
    weighted += rt.weighted_part_iou;
    delta += rt.mean_delta_e;
    cracks = std::max(cracks, rt.crack_fraction);
  }
  const double count = double(std::max<size_t>(1, kept.size()));
  return {{"views", kept.size()},
          {"min_part_iou", min_iou},
          {"mean_weighted_part_iou", weighted / count},
          {"mean_delta_e", delta / count},
          {"max_crack_fraction", cracks}};
}

// One file through RunStages as `svg360 run` streams it, renders dropped as views finish: the
// timed run and its peak memory. Then, untimed, the round trips. (They once kept their views'
// renders in the timed run itself, which put 124 MiB on its peak memory against the 82 that the
// run needs, dev medians, while --baseline measures the earlier build with --roundtrip-every 0;
// the times were the same within the machine's noise.)
nlohmann::json MeasureOne(const fs::path& file, const RunOptions& options, int roundtrip_every) {
  ThreadScope threads(options.threads);
  ViewStream stream;
  stream.keep_renders = false;
  const StageResults r = RunStages(file, options, stream);
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  // Samples the rasterizer filled: every view's pixels x supersample^2.
  const double samples = double(r.views.size()) * std::pow(double(r.asset.view_size) * options.render.supersample, 2);
  nlohmann::json j = {{"file", file.filename().string()},
                      {"parts", r.drawing.parts.size()},
                      {"triangles", r.asset.mesh.faces.size()},
                      {"views", r.views.size()},
                      {"view_px", r.asset.view_size},
                      {"paths_per_view", double(r.PathCount()) / r.views.size()},
                      {"render_msamples_per_cpu_s", r.seconds.render_cpu > 0 ? samples / r.seconds.render_cpu / 1e6 : 0},
                      {"peak_mib", usage.ru_maxrss / 1024.0},
                      {"seconds",
                       {{"input", r.seconds.input},
                        {"lift", r.seconds.lift},
                        {"lift_render_wall", r.seconds.lift + r.seconds.views},
                        {"views_wall", r.seconds.views},
                        {"render_cpu", r.seconds.render_cpu},
                        {"vectorize_refine_cpu", r.seconds.vectorize_cpu},
                        {"total", r.seconds.total}}}};
  if (roundtrip_every > 0 && !r.views.empty()) j["roundtrip"] = RoundTripFigures(file, options, roundtrip_every);
  return j;
}

// Runs MeasureOne in a child process (its peak memory is then its own).
nlohmann::json MeasureInChild(const fs::path& file, const RunOptions& options, int roundtrip_every) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    std::string text;
    int code = 0;
    try {
      text = MeasureOne(file, options, roundtrip_every).dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"file", file.filename().string()}, {"error", e.what()}}.dump();
      code = 3;
    }
    const char* p = text.data();
    size_t left = text.size();
    while (left > 0) {
      const ssize_t w = write(fds[1], p, left);
      if (w <= 0) break;
      p += w;
      left -= size_t(w);
    }
    close(fds[1]);
    _exit(code);
  }
  close(fds[1]);
  std::string text;
  char buffer[4096];
  ssize_t got;
  while ((got = read(fds[0], buffer, sizeof buffer)) > 0) text.append(buffer, size_t(got));
  close(fds[0]);
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  nlohmann::json j = text.empty() ? nlohmann::json{{"file", file.filename().string()}, {"error", "child crashed"}}
                                  : nlohmann::json::parse(text);
  if (!j.contains("peak_mib")) j["peak_mib"] = usage.ru_maxrss / 1024.0;  // an error: the child's whole peak
  return j;
}

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// --baseline: the same file through another svg360 binary's `bench` (an earlier commit's build),
// in the same run, so the two are timed under the same load. Its figures, or null on failure.
// The file is given twice and the second run is the one kept: like this build's (see
// kWarmUpRuns), the baseline's timed run follows a run of its own on the same file.
nlohmann::json MeasureBaseline(const std::string& binary, const fs::path& file, const RunOptions& options,
                               const std::string& frame) {
  const fs::path json = fs::temp_directory_path() / ("svg360-baseline-" + std::to_string(getpid()) + ".json");
  const std::string command = ShellQuote(binary) + " --threads " + std::to_string(options.threads) + " bench " +
                              ShellQuote(file.string()) + " --size " + std::to_string(options.input.size) + " --grid " +
                              ShellQuote(options.grid) + " --frame " + ShellQuote(frame) + " --roundtrip-every 0 --json " +
                              ShellQuote(json.string()) + " " + ShellQuote(file.string()) + " >/dev/null 2>&1";
  nlohmann::json out = nullptr;
  if (std::system(command.c_str()) == 0) {
    std::ifstream in(json);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("files") && !j["files"].empty() && !j["files"].back().contains("error")) out = j["files"].back();
  }
  std::error_code ignored;
  fs::remove(json, ignored);
  return out;
}

// With a baseline, this build runs each file once untimed before its timed run, as the baseline's
// timed run follows a run of its own: otherwise the order of the runs would put on this build
// alone the cost of following another process's run (docs/benchmarks.md, "run order").
constexpr int kWarmUpRuns = 1;

void PrintHeader(bool baseline) {
  std::printf("%-36s %5s %7s %6s %6s %6s %6s %9s %7s %7s %6s %7s%s\n", "file", "parts", "tris", "viewpx", "paths", "input",
              "lift", "lift+rend", "render", "vector", "total", "peakMiB", baseline ? "  base  speedup" : "");
}

void PrintRow(const nlohmann::json& j) {
  const auto& s = j["seconds"];
  std::printf("%-36s %5d %7d %6d %6.1f %6.2f %6.2f %9.2f %7.2f %7.2f %6.2f %7.0f", j["file"].get<std::string>().substr(0, 36).c_str(),
              j["parts"].get<int>(), j["triangles"].get<int>(), j["view_px"].get<int>(), j["paths_per_view"].get<double>(),
              s["input"].get<double>(), s["lift"].get<double>(), s["lift_render_wall"].get<double>(),
              s["render_cpu"].get<double>(), s["vectorize_refine_cpu"].get<double>(), s["total"].get<double>(),
              j["peak_mib"].get<double>());
  if (j.contains("baseline") && !j["baseline"].is_null()) {
    std::printf(" %6.2f %7.2fx", j["baseline"]["seconds"]["total"].get<double>(), j["speedup"].get<double>());
  }
  std::printf("\n");
}

// The figures of one file that go into the summary's medians.
void AddColumns(const nlohmann::json& j, std::map<std::string, std::vector<double>>& columns) {
  const auto& s = j["seconds"];
  for (const char* key : {"input", "lift", "lift_render_wall", "views_wall", "render_cpu", "vectorize_refine_cpu", "total"})
    columns[key].push_back(s[key].get<double>());
  for (const char* key : {"peak_mib", "view_px", "paths_per_view", "render_msamples_per_cpu_s"})
    columns[key].push_back(j[key].get<double>());
  if (j.contains("roundtrip")) {
    for (const char* key : {"min_part_iou", "mean_weighted_part_iou", "mean_delta_e", "max_crack_fraction"})
      columns[std::string("rt_") + key].push_back(j["roundtrip"][key].get<double>());
  }
  if (j.contains("baseline") && !j["baseline"].is_null()) {
    columns["baseline_total"].push_back(j["baseline"]["seconds"]["total"].get<double>());
    columns["baseline_peak_mib"].push_back(j["baseline"]["peak_mib"].get<double>());
    columns["speedup"].push_back(j["speedup"].get<double>());
  }
}

nlohmann::json PrintSummary(const std::map<std::string, std::vector<double>>& columns, size_t files) {
  std::printf("\n%-26s %10s %10s %10s\n", "figure", "median", "max", "min");
  nlohmann::json summary;
  for (const auto& [key, values] : columns) {
    const double med = Median(values), mx = *std::max_element(values.begin(), values.end()),
                 mn = *std::min_element(values.begin(), values.end());
    std::printf("%-26s %10.3f %10.3f %10.3f\n", key.c_str(), med, mx, mn);
    summary[key] = {{"median", med}, {"max", mx}, {"min", mn}};
  }
  std::printf("(%zu files; seconds are wall time unless _cpu; lift_render_wall = lift + the per-view loop; "
              "render_msamples_per_cpu_s = views x (view px x supersample)^2 / render CPU s / 1e6; speedup = baseline "
              "total / total, per file)\n",
              files);
  return summary;
}

}  // namespace

void BenchOptions::Check() const {
  run.Check();
  CheckOption(roundtrip_every >= 0, "--roundtrip-every", "must be 0 (off) or more");
  if (!baseline.empty() && !fs::exists(baseline)) throw InputError("--baseline " + baseline.string() + ": no such file");
}

nlohmann::json RunBench(const std::vector<fs::path>& files, const BenchOptions& options) {
  options.Check();
  const bool with_baseline = !options.baseline.empty();
  PrintHeader(with_baseline);
  nlohmann::json all = nlohmann::json::array();
  std::map<std::string, std::vector<double>> columns;
  for (const fs::path& file : files) {
    if (with_baseline)
      for (int k = 0; k < kWarmUpRuns; ++k) MeasureInChild(file, options.run, /*roundtrip_every=*/0);
    nlohmann::json j = MeasureInChild(file, options.run, options.roundtrip_every);
    if (j.contains("error")) {
      all.push_back(j);
      std::printf("%-36s error: %s\n", file.filename().string().substr(0, 36).c_str(), j["error"].get<std::string>().c_str());
      continue;
    }
    if (with_baseline) {
      j["baseline"] = MeasureBaseline(options.baseline.string(), file, options.run, ToString(options.run.frame));
      if (!j["baseline"].is_null()) j["speedup"] = j["baseline"]["seconds"]["total"].get<double>() / j["seconds"]["total"].get<double>();
    }
    all.push_back(j);
    PrintRow(j);
    AddColumns(j, columns);
  }
  const nlohmann::json summary = PrintSummary(columns, files.size());
  return {{"files", all}, {"summary", summary}};
}

}  // namespace svg360
