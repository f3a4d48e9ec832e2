// The driver: one function that lists the stages of `svg360 run` in order.
#pragma once

#include <filesystem>

#include "svg360/pipeline/options.h"

namespace svg360 {

struct RunSummary {
  int parts = 0, views = 0;
  int64_t triangles = 0;
  double seconds = 0;  // whole run
  double seconds_input = 0, seconds_lift = 0, seconds_render = 0, seconds_vectorize = 0;
  int64_t paths = 0;  // over all views
};

// Runs the whole pipeline on `input` and writes the output folder `output` atomically.
RunSummary RunPipeline(const std::filesystem::path& input, const std::filesystem::path& output,
                       const RunOptions& options);

// Sets the worker thread count for the whole process (0 = all cores) for the caller's lifetime.
class ThreadScope {
 public:
  explicit ThreadScope(int threads);
  ~ThreadScope();

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace svg360
