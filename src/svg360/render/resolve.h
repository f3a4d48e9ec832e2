// The rasterizer's second half (internal to render/): a tile's samples resolved into the view's
// pixels (colour by coverage, nearest depth, the majority part id, and with keep_samples every
// sample's part id).
#pragma once

#include <limits>
#include <utility>
#include <vector>

#include "svg360/render/raster_tiles.h"
#include "svg360/render/rasterizer.h"
#include "svg360/render/surface_reader.h"

namespace svg360::raster {

// What a pixel's samples add up to: colour weighted by coverage, coverage, nearest depth and the
// votes for its label.
struct PixelSum {
  cv::Vec3f color{0, 0, 0};
  float coverage = 0, min_depth = std::numeric_limits<float>::infinity();
  std::vector<std::pair<int, float>> votes;
  void Clear() {
    color = {0, 0, 0};
    coverage = 0;
    min_depth = std::numeric_limits<float>::infinity();
    votes.clear();
  }
  void Vote(int label, float weight) {
    for (auto& v : votes)
      if (v.first == label) {
        v.second += weight;
        return;
      }
    votes.emplace_back(label, weight);
  }
  // The label with the most weight (ties to the one seen first, in scan order).
  int Majority() const {
    int best = 0;
    float best_w = -1;
    for (const auto& v : votes)
      if (v.second > best_w) {
        best_w = v.second;
        best = v.first;
      }
    return best;
  }
};

// Every pixel of the tile in `layers` through the general per-sample resolve (see-through faces
// blended over the opaque ones); `sum` is scratch kept from tile to tile.
void ResolveTile(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, PixelSum& sum,
                 ViewRender& out);

// The same for a tile with nothing see-through whose opaque layer holds sample words
// (SurfaceReader::Words): pixels one word covers are written eight at a time, the others take a
// glance, then the per-face or per-sample reads.
void ResolveRawTile(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, ViewRender& out);

}  // namespace svg360::raster
