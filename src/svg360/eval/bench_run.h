// `svg360 bench`'s work: the stages of `svg360 run` on every SVG given, each in its own child
// process so that its peak memory is its own; per-stage timings, paths per view, round-trip
// fidelity, and with a baseline binary (an earlier build) its time on the same file in the same
// run. A benchmark, not a test: the machine's load shows.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "svg360/pipeline/options.h"

namespace svg360 {

struct BenchOptions {
  RunOptions run;                      // input size, grid, frame, threads as for `svg360 run`
  int roundtrip_every = 5;             // round-trip every N-th view (0 = off)
  std::filesystem::path baseline;      // another svg360 binary to time on every file; empty = none
  void Check() const;
};

// Measures every file, printing a row per file and then the summary on stdout; returns
// {"files": [...], "summary": {...}} (each figure's median, max and min).
nlohmann::json RunBench(const std::vector<std::filesystem::path>& files, const BenchOptions& options);

}  // namespace svg360
