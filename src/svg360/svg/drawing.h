// The SVG input stage, part 4: the Drawing — raster, per-element layers, part table, part map
// and palette of one input SVG. Everything later stages know about the input comes from here.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/svg/document.h"
#include "svg360/svg/gradient.h"
#include "svg360/svg/renderer.h"
#include "svg360/svg/style.h"

namespace svg360 {

struct InputOptions {
  // Raster side in pixels (the longest side of the canvas). Default 512.
  int size = 512;
  // One part per drawable element, or per top-level group. Default: elements.
  PartMode parts = PartMode::kElements;
  LoadOptions load;
  // Most bytes the per-element layers may hold (they are cropped to each element's coverage);
  // a file that needs more is refused. Default 4 GiB (set from --max-memory).
  size_t max_layer_bytes = size_t{4} << 30;

  void Check() const;
};

// How closely a part's gradient geometry (or embedded image placement) must reproduce its
// element's own rendering to be drawn as a gradient (an image): mean CIEDE2000, mean alpha error
// of 255.
inline constexpr double kGradientMatchDeltaE = 1.0;
inline constexpr double kGradientMatchAlpha = 3.0;

struct Part {
  int label = 0;        // value in part maps, 1..N in paint order (0 = background)
  std::string id;       // element id, stable across all outputs
  std::string name;     // what the author called it (Document::PartName), else the id
  std::string tag;      // element name
  int paint_order = 0;  // 0-based index in paint order
  Paint fill;           // as resolved from the document
  // Filled with a gradient that svg360 draws as one: its geometry, kept only where it reproduces
  // librsvg's rendering of the element (mean CIEDE2000 <= kGradientMatchDeltaE, alpha within
  // kGradientMatchAlpha); otherwise the views trace the part's colours as bands.
  std::optional<GradientGeometry> gradient;
  // An embedded raster <image> that svg360 draws as an image: the element as every view writes
  // it (x, y, width, height, preserveAspectRatio, href: no id, transform, paint or opacity), and
  // its user space to the input raster; kept only where drawing it so reproduces its layer.
  struct EmbeddedImage {
    std::string element;
    Affine2 to_raster;
  };
  std::optional<EmbeddedImage> image;
  // The part's representative colour: its solid fill; for a gradient, the area-weighted mean of
  // its rendered pixels; for stroke-only shapes, the stroke; else the measured mean colour.
  Rgb color;
  // The colour is its rendered pixels' mean, not a fill the document states: the document has
  // a <style> sheet, whose rules svg360 does not resolve (librsvg renders them).
  bool color_measured = false;
  double opacity = 1.0;  // opacity x fill-opacity (x colour alpha), as resolved
  std::optional<Rgb> stroke;
  double stroke_width = 0;  // user units of the element (before its transforms)
  double stroke_opacity = 1.0;  // opacity x stroke-opacity
  std::string stroke_linecap = "butt", stroke_linejoin = "miter";
  // It draws markers (marker-start, -mid, -end: arrowheads), painted as shapes of their own, so
  // it is not a plain stroke for the line path.
  bool markers = false;
  double peak_alpha = 1.0;    // the most opaque its layer paints anywhere (0..1)
  // Painted by a gradient svg360 draws (`gradient`) with a translucent stop: a glow or a soft
  // highlight, fading out where it is painted. It is drawn wherever it paints (DrawnAlpha), is
  // seen through (IsSeeThrough) and covers what it is painted over wherever it paints.
  bool fades = false;
  int64_t visible_area = 0;   // pixels where this part wins the part map
  int64_t coverage_area = 0;  // pixels its own layer covers (alpha > 0), also where hidden
  cv::Rect bbox;              // of its coverage, in raster pixels
};

// Below this opacity a part is see-through: the renderer blends it (a body) and the tracer draws
// what lies under it whole beneath it.
inline constexpr double kSeeThroughOpacity = 0.98;

// The opacity a part is seen through at: its opacity; for an embedded image, at most the peak
// alpha of its pixels (a translucent picture: what lies under it shows as under a veil).
double SeeThroughOpacity(const Part& part);

// Whether the lift and the tracer treat a part as see-through: below kSeeThroughOpacity, or it
// fades (a gradient with a translucent stop: its own alpha says how much shows through it).
bool IsSeeThrough(const Part& part);

// The alpha (0..255) from which a part's layer counts as drawn, for its shape: half its peak
// alpha (antialiased edges, soft shadows), or any alpha for a part that fades (a glow's shape
// is all of it, its fade is drawn by its gradient).
double DrawnAlpha(const Part& part);

// One element rendered alone, cropped to where its alpha is non-zero.
struct Layer {
  cv::Rect roi;  // in raster pixels
  cv::Mat rgba;  // roi-sized straight RGBA
  // Alpha in [0,1] at raster pixel (x, y); 0 outside the roi.
  float AlphaAt(int x, int y) const {
    if (!roi.contains({x, y})) return 0.f;
    return rgba.at<cv::Vec4b>(y - roi.y, x - roi.x)[3] / 255.f;
  }
};

struct PaletteEntry {
  Rgb color;
  double weight = 0;  // visible pixels carrying this colour
};

struct Drawing {
  Document doc;
  CanvasTransform canvas;
  cv::Mat raster;             // CV_8UC4 straight RGBA, size x size
  std::vector<Part> parts;    // paint order; parts[i].label == i + 1
  std::vector<Layer> layers;  // layers[i] belongs to parts[i]
  cv::Mat part_map;           // CV_16UC1, argmax_i alpha_i * prod_{j>i} (1 - alpha_j); 0 = background
  std::vector<PaletteEntry> palette;  // distinct fill colours, heaviest first
  // The parts are the regions a line icon's strokes enclose (SolidifyLines, lines/lines.h): the
  // outline is the designer's own straight runs and arcs, not a traced or faceted one.
  bool solidified_lines = false;

  int size() const { return raster.cols; }
  int64_t ForegroundPixels() const;  // raster alpha > 0
};

// Runs the whole input stage. Throws InputError for unusable files.
Drawing LoadDrawing(const std::filesystem::path& path, const InputOptions& options);
Drawing BuildDrawing(Document doc, const InputOptions& options);

// The part map rule alone: labels (1-based layer index) from layers in paint order. Pixels with
// `foreground` alpha 0 are background; foreground pixels no layer covers take the nearest label.
// A part that fades (`fades[i]`, empty: none) shows wherever it paints over what is under it
// (a glow over a body: the body is traced whole beneath it), as it contributes its coverage.
cv::Mat ComputePartMap(const std::vector<Layer>& layers, const cv::Mat& raster, const std::vector<uint8_t>& fades = {});

// Recomputes what follows from the layers: the part map, every part's visible area and the
// palette (distinct fill colours weighted by visible area; a gradient adds its stops).
void FinishDrawing(Drawing& drawing);

nlohmann::json PartsToJson(const Drawing& drawing);
nlohmann::json PaletteToJson(const Drawing& drawing);
// Writes raster.png, partmap.png (false colours) and parts.json into `dir`.
void WriteInputDebug(const Drawing& drawing, const std::filesystem::path& dir);

}  // namespace svg360
