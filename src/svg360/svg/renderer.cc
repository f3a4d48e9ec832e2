#include "svg360/svg/renderer.h"

#include <cairo.h>
#include <librsvg/rsvg.h>

#include <algorithm>
#include <cstring>

#include "svg360/util/error.h"

namespace svg360 {

namespace {
RsvgHandle* AsHandle(void* p) { return static_cast<RsvgHandle*>(p); }
}  // namespace

SvgRenderer::SvgRenderer(const Document& doc, int size) : source_(doc.source) {
  CheckOption(size >= 8 && size <= 8192, "--size", "must be between 8 and 8192 pixels");
  const std::string text = doc.Serialize();
  GError* error = nullptr;
  // No base file: librsvg cannot resolve any relative reference, so nothing outside is read.
  RsvgHandle* handle = rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(text.data()), text.size(), &error);
  if (!handle) {
    const std::string message = error ? error->message : "unknown error";
    if (error) g_error_free(error);
    throw InputError(source_ + ": librsvg cannot load it: " + message);
  }
  handle_ = handle;
  transform_.size = size;
  transform_.scale = size / std::max(doc.view_width, doc.view_height);
  transform_.offset_x = (size - doc.view_width * transform_.scale) / 2.0;
  transform_.offset_y = (size - doc.view_height * transform_.scale) / 2.0;
  transform_.view_x = doc.view_x;
  transform_.view_y = doc.view_y;
  view_width_ = doc.view_width;
  view_height_ = doc.view_height;
  // Render against the canvas we computed, whatever width/height the file declares.
  rsvg_handle_set_dpi(handle, 96.0);
}

SvgRenderer::SvgRenderer(const Document& doc, const CanvasTransform& transform) : SvgRenderer(doc, transform.size) {
  transform_ = transform;
}

SvgRenderer::~SvgRenderer() {
  if (handle_) g_object_unref(AsHandle(handle_));
}

cv::Mat SvgRenderer::RenderDocument() const { return Render(nullptr); }

cv::Mat SvgRenderer::RenderElement(const std::string& id, cv::Rect& roi) const {
  const std::string ref = "#" + id;
  return Render(ref.c_str(), &roi);
}

namespace {

// Where a premultiplied ARGB32 buffer has non-zero alpha: what cv::boundingRect of its alpha
// channel gives, read before any pixel is converted.
cv::Rect AlphaBox(const unsigned char* data, int width, int height, int stride) {
  int x0 = width, x1 = -1, y0 = height, y1 = -1;
  for (int y = 0; y < height; ++y) {
    const uint32_t* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    int first = 0;
    while (first < width && (row[first] >> 24) == 0) ++first;
    if (first == width) continue;
    int last = width - 1;
    while ((row[last] >> 24) == 0) --last;
    x0 = std::min(x0, first);
    x1 = std::max(x1, last);
    y0 = std::min(y0, y);
    y1 = y;
  }
  return x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

}  // namespace

cv::Mat SvgRenderer::Render(const char* id, cv::Rect* crop) const {
  const int size = transform_.size;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, size, size);
  cairo_t* cr = cairo_create(surface);
  const RsvgRectangle viewport{transform_.offset_x, transform_.offset_y, view_width_ * transform_.scale,
                               view_height_ * transform_.scale};
  GError* error = nullptr;
  const gboolean ok = id ? rsvg_handle_render_layer(AsHandle(handle_), cr, id, &viewport, &error)
                         : rsvg_handle_render_document(AsHandle(handle_), cr, &viewport, &error);
  if (error) g_error_free(error);
  cairo_surface_flush(surface);
  cv::Mat out;
  const unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  if (crop) {
    // Only the element's box is converted: a layer covers a small part of the canvas, which
    // was converted whole for every element.
    *crop = ok ? AlphaBox(data, size, size, stride) : cv::Rect();
    out = crop->empty() ? cv::Mat(0, 0, CV_8UC4)
                        : UnpremultiplyArgb32(data + static_cast<size_t>(crop->y) * stride + size_t(crop->x) * 4,
                                              crop->width, crop->height, stride);
  } else if (ok || id) {
    out = UnpremultiplyArgb32(data, size, size, stride);
    if (!ok) out.setTo(cv::Scalar::all(0));
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  if (!ok && !id) throw InputError(source_ + ": librsvg failed to render the document");
  return out;
}

cv::Mat UnpremultiplyArgb32(const unsigned char* data, int width, int height, int stride) {
  cv::Mat out(height, width, CV_8UC4);
  for (int y = 0; y < height; ++y) {
    const uint32_t* src = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    cv::Vec4b* dst = out.ptr<cv::Vec4b>(y);
    for (int x = 0; x < width; ++x) {
      const uint32_t p = src[x];
      const uint32_t a = p >> 24;
      if (a == 0) {
        dst[x] = {0, 0, 0, 0};
        continue;
      }
      const uint32_t r = (p >> 16) & 255, g = (p >> 8) & 255, b = p & 255;
      if (a == 255) {  // opaque: (c 255 + 127) / 255 is c, without three divisions
        dst[x] = {static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b), 255};
        continue;
      }
      dst[x] = {static_cast<uint8_t>((r * 255 + a / 2) / a), static_cast<uint8_t>((g * 255 + a / 2) / a),
                static_cast<uint8_t>((b * 255 + a / 2) / a), static_cast<uint8_t>(a)};
    }
  }
  return out;
}

}  // namespace svg360
