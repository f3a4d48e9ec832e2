// Small helpers the benchmark commands share for their reports: statistics over per-file
// figures and the header facts (date, machine) every generated report starts with.
#pragma once

#include <string>
#include <vector>

namespace svg360::cli {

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

}  // namespace svg360::cli
