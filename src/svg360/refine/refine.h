// SVG refinement (SVG360 §3.3): drop micro paths, merge redundant layers, align colours to the
// input palette (CIEDE2000, with a near-black bias) so a part keeps its colour in every view,
// and write every paint attribute explicitly.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "svg360/svg/drawing.h"
#include "svg360/vectorize/vectorize.h"

namespace svg360 {

struct RefineOptions {
  // Subpaths smaller than this many pixels are removed; 0 = automatic: 6 px at 512 px, scaled
  // with the view area.
  double min_area = 0;
  // A traced colour snaps to the nearest palette colour when its CIEDE2000 is below this
  // (default 12).
  double palette_delta_e = 12.0;
  // Colours darker than this L* snap to the darkest palette colour first (default 20), when it
  // is within twice palette_delta_e: dark outlines stay one black.
  double near_black_lightness = 20.0;

  void Check() const;
  double MinAreaFor(int size) const;
};

// Statistics of one refinement, for the manifest and the benchmark.
struct RefineStats {
  int removed_subpaths = 0;
  int merged_layers = 0;
  int snapped_colors = 0;
  int unsnapped_colors = 0;
};

// Below this CIEDE2000 a colour is that palette colour (traced or rounded), whatever else applies.
constexpr double kSamePaletteColorDeltaE = 1.0;

// Snaps one colour to the palette as described in RefineOptions; returns it unchanged when no
// palette colour is close enough. A colour within kSamePaletteColorDeltaE of a palette colour
// keeps that colour.
Rgb AlignToPalette(Rgb color, const std::vector<PaletteEntry>& palette, const RefineOptions& options,
                   bool* snapped = nullptr);

RefineStats RefineView(VectorView& view, const std::vector<PaletteEntry>& palette, const RefineOptions& options);

}  // namespace svg360
