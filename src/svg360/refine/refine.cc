#include "svg360/refine/refine.h"

#include <algorithm>
#include <cmath>

#include "svg360/util/error.h"

namespace svg360 {

void RefineOptions::Check() const {
  CheckOption(min_area >= 0, "--min-area", "must be >= 0");
  CheckOption(palette_delta_e >= 0 && palette_delta_e <= 100, "--palette-delta-e", "must be 0 to 100");
  CheckOption(near_black_lightness >= 0 && near_black_lightness <= 100, "--near-black", "must be 0 to 100");
}

double RefineOptions::MinAreaFor(int size) const {
  if (min_area > 0) return min_area;
  return 6.0 * (size / 512.0) * (size / 512.0);
}

Rgb AlignToPalette(Rgb color, const std::vector<PaletteEntry>& palette, const RefineOptions& options, bool* snapped) {
  if (snapped) *snapped = false;
  if (palette.empty()) return color;
  const Lab lab = ToLab(color);
  double best = 1e300;
  Rgb nearest = color;
  for (const PaletteEntry& e : palette) {
    const double d = DeltaE2000(lab, ToLab(e.color));
    if (d < best) {
      best = d;
      nearest = e.color;
    }
  }
  // A colour of the palette itself (up to rounding) stays what the designer chose, even a dark
  // one beside a darker outline colour.
  if (best < kSamePaletteColorDeltaE) {
    if (snapped) *snapped = true;
    return nearest;
  }
  if (lab.L < options.near_black_lightness) {
    const auto darkest = std::min_element(palette.begin(), palette.end(), [](const PaletteEntry& a, const PaletteEntry& b) {
      return ToLab(a.color).L < ToLab(b.color).L;
    });
    if (DeltaE2000(lab, ToLab(darkest->color)) < 2 * options.palette_delta_e) {
      if (snapped) *snapped = true;
      return darkest->color;
    }
  }
  if (best < options.palette_delta_e) {
    if (snapped) *snapped = true;
    return nearest;
  }
  return color;
}

RefineStats RefineView(VectorView& view, const std::vector<PaletteEntry>& palette, const RefineOptions& options) {
  options.Check();
  RefineStats stats;
  const double min_area = options.MinAreaFor(view.size);
  // A gradient's layers keep their colours unless they are a palette colour already: snapping
  // a ramp's samples to the nearest flat colour bands it.
  RefineOptions exact = options;
  exact.palette_delta_e = kSamePaletteColorDeltaE;
  exact.near_black_lightness = 0;
  for (PartVector& part : view.parts) {
    for (ColorLayer& layer : part.layers) {
      const size_t before = layer.subpaths.size();
      layer.subpaths.erase(std::remove_if(layer.subpaths.begin(), layer.subpaths.end(),
                                          [&](const Subpath& s) { return std::abs(s.area) < min_area; }),
                           layer.subpaths.end());
      stats.removed_subpaths += int(before - layer.subpaths.size());
      bool snapped = false;
      layer.color = AlignToPalette(layer.color, palette, part.gradient ? exact : options, &snapped);
      (snapped ? stats.snapped_colors : stats.unsnapped_colors)++;
    }
    // Layers are stacked (each covers the ones above it): a layer with the colour of the one
    // right beneath it adds nothing, so it merges into it.
    std::vector<ColorLayer> kept;
    for (ColorLayer& layer : part.layers) {
      if (layer.subpaths.empty()) continue;
      if (!kept.empty() && kept.back().color == layer.color) {
        kept.back().pixels += layer.pixels;
        ++stats.merged_layers;
        continue;
      }
      kept.push_back(std::move(layer));
    }
    part.layers = std::move(kept);
  }
  view.parts.erase(std::remove_if(view.parts.begin(), view.parts.end(), [](const PartVector& p) { return p.layers.empty() && p.strokes.empty(); }),
                   view.parts.end());
  return stats;
}

}  // namespace svg360
