// Small helpers the benchmarks (eval/bench3d, eval/ablation, ...) share for their reports: statistics over per-file
// figures and the header facts (date, machine) every generated report starts with.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace svg360 {

double Median(std::vector<double> values);  // 0 for none
double Mean(const std::vector<double>& values);
double Min(const std::vector<double>& values);
double Max(const std::vector<double>& values);
// Today's date (UTC) as YYYY-MM-DD.
std::string Today();
// "Linux 6.1.0 x86_64, 2 cores".
std::string Machine();
// `value` with `decimals` digits after the point.
std::string Fixed(double value, int decimals = 3);
// Writes `contents` to `path` atomically, making its folder; nothing for an empty path.
void WriteReportFile(const std::filesystem::path& path, const std::string& contents);

// What a benchmark returns: its Markdown report and its JSON results (the caller writes them).
struct BenchReport {
  std::string markdown, json;
};

}  // namespace svg360
