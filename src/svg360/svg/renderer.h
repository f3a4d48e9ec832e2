// The SVG input stage, part 3: rasterize with librsvg + cairo.
//
// The canvas (viewBox) is scaled so that its longest side is `size` pixels and centred in a
// size x size square. Output is straight (un-premultiplied) RGBA, R first, as cairo's own PNG
// writer (and so rsvg-convert) produces it.
#pragma once

#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>

#include "svg360/svg/canvas.h"
#include "svg360/svg/document.h"

namespace svg360 {

class SvgRenderer {
 public:
  // Loads the sanitized document into librsvg. Throws InputError naming the file when librsvg
  // refuses it.
  SvgRenderer(const Document& doc, int size);
  // Renders with an explicit canvas mapping (e.g. the input seen in a view's frame).
  SvgRenderer(const Document& doc, const CanvasTransform& transform);
  ~SvgRenderer();
  SvgRenderer(const SvgRenderer&) = delete;
  SvgRenderer& operator=(const SvgRenderer&) = delete;

  const CanvasTransform& transform() const { return transform_; }
  // The whole document.
  cv::Mat RenderDocument() const;
  // One element alone (and its subtree), in its document position: its full coverage, also
  // where later elements would hide it, cropped to where its alpha is non-zero (`roi` receives
  // the crop). Empty, with an empty roi, when it paints nothing or librsvg cannot find it.
  cv::Mat RenderElement(const std::string& id, cv::Rect& roi) const;

 private:
  // The document (id null) or one element; cropped to its alpha's box when `crop` is given.
  cv::Mat Render(const char* id, cv::Rect* crop = nullptr) const;
  std::string source_;
  void* handle_ = nullptr;  // RsvgHandle*
  CanvasTransform transform_;
  double view_width_ = 0, view_height_ = 0;
};

// Converts a cairo ARGB32 (premultiplied, native endian) buffer into straight RGBA, rounding as
// cairo's PNG writer does.
cv::Mat UnpremultiplyArgb32(const unsigned char* data, int width, int height, int stride);

}  // namespace svg360
