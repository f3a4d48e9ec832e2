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

// The root's width and height attributes of every view (issue 17 §1: the input's, grown as its
// canvas was). Empty: the raster's side in pixels.
struct SvgSize {
  std::string width, height;
};

// The view as a standalone SVG document: one <g id="part-ID" data-part="ID" data-name="NAME"
// inkscape:label="NAME"> with a <title>NAME</title> (the part's name: Part::name, else its id)
// per visible part, back to front, holding <path d fill fill-rule [fill-opacity]/> layers. The
// viewBox is the view's raster square in the coordinates of view.frame.
// With `outline`, every path is drawn as a thin black outline without fill: the path
// visualization of the paper's figures.
std::string WriteViewSvg(const VectorView& view, const std::vector<Part>& parts, const SvgSize& svg_size = {},
                         bool outline = false);

// "part-" + a part id made safe for XML ids and CSS selectors.
std::string PartElementId(const std::string& part_id);

}  // namespace svg360
