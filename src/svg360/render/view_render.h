// One rendered view as every later stage sees it (the rasterizer, the splatter, an imported views
// folder): colours, part ids, depth and, for tracing, the part id of every sample.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "svg360/camera/camera.h"

namespace svg360 {

// Where the built-in lift's surfaces take their colour: the input raster straight along z (every
// vertex's texture position is its x, y on the input raster), so the input-raster point a pixel
// shows follows from its depth.
struct InputProjection {
  Camera camera;                  // the view's
  int input_size = 0;             // input raster side, pixels per object unit
  Eigen::Vector2d input_center;   // input-raster position of the object origin
  // The input-raster point (continuous pixels) the view shows at pixel centre (x + 0.5, y + 0.5)
  // where the nearest surface is at `depth`.
  Eigen::Vector2d InputPoint(int x, int y, float depth) const {
    const Eigen::Vector3d p = camera.Unproject(x + 0.5, y + 0.5, depth);
    return {input_center.x() + input_size * p.x(), input_center.y() - input_size * p.y()};
  }
};

struct ViewRender {
  ViewAngle view;
  cv::Mat rgba;    // CV_8UC4 straight alpha
  cv::Mat labels;  // CV_16UC1, 0 = background
  cv::Mat depth;   // CV_32FC1, +inf = background; smaller = closer
  // With RenderOptions::keep_samples: (size * supersample)^2 part ids, of the surface at every
  // sample (0 = background; see-through surfaces count when opacity > 0.5). CV_8UC1 where every
  // id fits a byte (FaceTexels::max_label <= 255: half the memory of the largest per-view
  // buffer, which the resolve writes and the vectorizer reads part by part), else CV_16UC1.
  cv::Mat sample_labels;
  // Where the asset has see-through parts (HasSeeThroughParts): the part ids with those parts
  // taken away, per pixel and per sample as `labels` and `sample_labels`; empty otherwise. The
  // tracer draws a part under a see-through decal whole, and the decal over it.
  cv::Mat under_labels, under_sample_labels;
  int supersample = 1;
  // The built-in lift's views (an asset with body textures); unset for imported assets.
  std::optional<InputProjection> from_input;
};

}  // namespace svg360
