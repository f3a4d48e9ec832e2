// Asset3D: what every lifter produces and the renderer consumes — a closed triangle mesh whose
// faces carry a body, and per body a front and a back texture (colour + part id per texel).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/svg/renderer.h"

namespace svg360 {

struct BodyTexture {
  int part_label = 0;  // the body's own part label (1-based, as in the part table)
  cv::Rect roi;        // texture area in input-raster pixels
  cv::Mat front_rgba;  // roi-sized straight RGBA (colour bled outward past the silhouette)
  cv::Mat back_rgba;
  cv::Mat front_labels;  // roi-sized CV_16U: the part each texel shows (body or one of its decals)
  cv::Mat back_labels;
  float opacity = 1.f;  // < 1: the body is see-through (blended by the renderer)
};

struct Mesh {
  std::vector<Eigen::Vector3f> positions;  // object units (../shared/DESIGN.md conventions)
  std::vector<Eigen::Vector2f> uvs;        // continuous input-raster pixel coordinates
  std::vector<Eigen::Vector3i> faces;      // counter-clockwise seen from outside
  std::vector<int> face_body;              // index into Asset3D::bodies
  std::vector<uint8_t> face_back;          // 1 = samples the back texture

  // Edges used by a number of faces other than two (0 for a closed, watertight mesh).
  int64_t CountNonManifoldEdges() const;
};

struct Asset3D {
  Mesh mesh;
  std::vector<BodyTexture> bodies;
  int size = 0;              // input raster side (pixels): every view is size x size
  // The view frame, one for all views: pixels per object unit and the image position of the
  // object origin. FitFrame() sets it; initially it overlays the input raster exactly.
  double scale = 0;
  Eigen::Vector2d center{0, 0};
  // Input-raster position of the object origin (the drawing's bounding-box centre).
  Eigen::Vector2d input_center{0, 0};
  bool has_labels = true;    // texels carry true part ids (false for imported assets)
  double bounding_radius = 0;  // max distance of a vertex from the origin, object units
};

enum class FrameMode {
  kFit,    // shrink (never enlarge) so the asset's bounding sphere fits every view, centred
  kInput,  // the input raster's scale and position: view (0, 0) overlays the input exactly
};
FrameMode ParseFrameMode(const std::string& text);  // "fit" | "input"
std::string ToString(FrameMode mode);

// The input's canvas mapping moved into the asset's view frame: rendering the input SVG with it
// gives the reference that view (0, 0) must reproduce.
CanvasTransform ViewFrameTransform(const CanvasTransform& input, const Asset3D& asset);

// Sets asset.scale and asset.center for `mode`.
void FitFrame(Asset3D& asset, FrameMode mode);

}  // namespace svg360
