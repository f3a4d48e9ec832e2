// `svg360 bench-splat`'s work: CPU splatting of a Gaussian asset over a grid of views (issue 20:
// 51 views at 512 px of 500 000 Gaussians) timed against the triangle rasterizer on the mesh the
// Gaussians were made from, and with one thread against all, in the same run.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "svg360/render/rasterizer.h"

namespace svg360 {

struct SplatBenchOptions {
  std::filesystem::path input;  // the SVG lifted: its mesh is the baseline, its Gaussians are splatted
  std::filesystem::path ply;    // splat this PLY instead (our axes, in object units); empty = none
  size_t count = 530000;        // Gaussians made from the lifted surface (about 526 000 on the dolphin)
  int size = 512;               // input raster side in pixels
  std::string grid = "default";
  SplatFilter filter = SplatFilter::kAntialiased;
  bool single_thread = true;    // also time one thread (takes as long as the rest)
  int threads = 0;              // 0 = all cores
  void Check() const;
};

// Prints the figures on stdout and returns them.
nlohmann::json RunSplatBench(const SplatBenchOptions& options);

}  // namespace svg360
