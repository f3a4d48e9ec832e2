#include "svg360/svg/renderer.h"

#include <cairo.h>
#include <librsvg/rsvg.h>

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

cv::Mat SvgRenderer::RenderElement(const std::string& id) const {
  const std::string ref = "#" + id;
  return Render(ref.c_str());
}

cv::Mat SvgRenderer::Render(const char* id) const {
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
  if (ok || id) {
    out = UnpremultiplyArgb32(cairo_image_surface_get_data(surface), size, size,
                              cairo_image_surface_get_stride(surface));
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  if (!ok && !id) throw InputError(source_ + ": librsvg failed to render the document");
  if (!ok) out.setTo(cv::Scalar::all(0));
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
