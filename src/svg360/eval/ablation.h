// `svg360 ablation`'s work: the propagation modes of SVG360 §3.2 measured against ground truth.
// Our own lifted assets know the part id of every rendered pixel; each mode gets the views without
// them (colours, depth, cameras) and its propagated ids are scored against them. Optionally
// (svg_metrics) every mode also runs the whole pipeline and the family metrics of `eval` are
// taken on its SVGs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "svg360/eval/report.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/segment/segment.h"

namespace svg360 {

struct AblationOptions {
  int size = 512;                  // input raster side in pixels (--frame fit: the views' side too)
  std::string grid = "default";    // views, as for run
  std::vector<std::string> modes;  // empty = all: spatial/geometric ... auto none (AblationModeNames)
  bool svg_metrics = false;        // also run the whole pipeline per mode and take eval's metrics
  SegmentOptions segment;          // the propagation's tolerances (mode and read set per mode)
  DepthModel depth_model = DepthModel::kObject;
  int threads = 0;                 // 0 = all cores
  void Check() const;
};

// "spatial/geometric spatial/appearance ... none", for --help and messages.
std::string AblationModeNames();

// Every chosen mode on every file; the Markdown report and the JSON results.
BenchReport RunAblation(const std::vector<std::filesystem::path>& files, const AblationOptions& options);

}  // namespace svg360
