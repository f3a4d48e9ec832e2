// Part-wise vectorization of one rendered view (SVG360 §3.3, with potrace in VTracer's role):
// every part is traced on its own so no path crosses a part boundary; parts are stacked back to
// front and each extends a little under the parts in front of it, so no cracks show; a part
// with shading or a gradient becomes at most `max_layers` stacked colour layers.
#pragma once

#include <optional>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/render/view_render.h"
#include "svg360/svg/drawing.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

struct VectorizeOptions {
  TraceOptions trace;
  // Most colour layers per part (default 4).
  int max_layers = 4;
  // A part needs another layer until 98 % of its interior pixels are within this CIEDE2000 of
  // their layer's colour (default 6).
  double layer_delta_e = 6.0;
  // Parts filled with a gradient: at least this many layers allowed (default 8) and pixels
  // within this CIEDE2000 of their layer (default 3), since four layers at 6 leave a ramp banded:
  // the croissant's front view was at mean CIEDE2000 1.35 against the input (issue 17 §1).
  int gradient_max_layers = 8;
  double gradient_layer_delta_e = 3.0;
  // Parts whose gradient the input stage modelled (Part::gradient) are drawn with an SVG
  // gradient wherever the view's map to the input is near enough affine over the part: within
  // this mean CIEDE2000 of the gradient at each pixel's own input point (default 1.0); elsewhere,
  // and with svg_gradients off, as bands of flat colour (the layers above).
  bool svg_gradients = true;
  double gradient_fit_delta_e = 1.0;
  // Embedded images the input stage could place (Part::image) are drawn as the image, clipped to
  // the part's traced shape, wherever the view's map to the input is within this mean distance
  // (input pixels, default 0.5) of affine over the part; elsewhere traced as colour layers.
  double image_fit_px = 0.5;
  // How far (pixels) a part's traced region extends under the parts in front of it (default 2).
  int overlap_px = 2;
  // Parts with a solid fill keep exactly their fill colour as one layer (right for flat
  // shading); false clusters every part's colours (toon shading, imported views).
  bool trust_part_colors = true;
  // Where path coordinates are written (default: the view's pixels; the pipeline sets the
  // input's user units).
  PathFrame frame;

  void Check() const;
};

struct ColorLayer {
  Rgb color;
  std::vector<Subpath> subpaths;  // one <path>, even-odd filled
  int64_t pixels = 0;             // pixels of the view this layer shows (not counting layers on top)
};

// A part drawn as lines (line icons, lines/lines.h): centre-line subpaths stroked as the input's
// element was, never filled. One <path>.
struct StrokeLayer {
  Rgb color;
  double opacity = 1.0;
  double width = 1.0;  // in the view's frame units (the input's user units in a run)
  std::string linecap = "round", linejoin = "round";
  std::vector<std::string> subpaths;  // "M x y L ..." (open) or "... Z" (closed)
};

struct PartVector {
  int label = 0;                  // part label (1-based, as in the part table)
  double opacity = 1.0;           // from the part table
  std::vector<ColorLayer> layers;  // bottom to top; each covers the ones above it
  std::vector<StrokeLayer> strokes;  // line icons: drawn over the layers (none for fills)
  int64_t visible_pixels = 0;
  // Filled with a gradient: its layer colours sample a ramp, they are not palette colours.
  bool gradient = false;
  // Drawn with this gradient (one layer, its colour the part's mean): to_raster maps gradient
  // space to the view's frame units. Unset: the layers' flat colours.
  std::optional<GradientGeometry> gradient_fill;
  // Drawn as the input's embedded image (Part::image), clipped to the one layer's paths: the map
  // from the image element's user space to the view's frame units. Unset: the layers' colours.
  std::optional<Affine2> image_fill;
};

struct VectorView {
  int size = 0;     // raster side, pixels
  PathFrame frame;  // the coordinates its paths are written in
  std::vector<PartVector> parts;  // back to front
  int PathCount() const;
};

// Back-to-front order of the parts visible in `view` (labels): across each boundary between two
// parts the one with the smaller depth is in front; where depths agree (a decal on its body) the
// part painted later in the input is in front. Cycles break towards paint order.
std::vector<int> PartOrder(const ViewRender& view);

VectorView VectorizeView(const ViewRender& view, const std::vector<Part>& parts, const VectorizeOptions& options);

// `mask` (CV_8U, 0 / 255) dilated by the elliptical disc cv::getStructuringElement(
// MORPH_ELLIPSE, {2 radius + 1, 2 radius + 1}), over `where` only (a where-sized CV_8U; nothing
// outside `mask` counts): cv::dilate's bytes, from one pass per disc row over the mask rows
// dilated horizontally instead of one pass per disc point.
cv::Mat DilateByDisc(const cv::Mat& mask, const cv::Rect& where, int radius);

// In place over `where`: mask |= DilateByDisc(mask, where, radius) & within, with `within` a
// mask-sized CV_8U (0 / 255), the same bytes without the dilated copy: the bottom layer's overlap
// under the parts in front, made without zeroing a copy and ANDing it over the front parts' box.
void GrowUnder(cv::Mat& mask, const cv::Mat& within, const cv::Rect& where, int radius);

}  // namespace svg360
