// Asset3D: what every lifter produces and the renderer consumes — a closed triangle mesh whose
// faces carry a body, and per body a front and a back texture (colour + part id per texel).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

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
  int size = 0;              // input raster side (pixels): the frame of every view
  double scale = 0;          // pixels per object unit (== size)
  Eigen::Vector2d center{0, 0};  // input-raster position of the object origin (drawing bbox centre)
  bool has_labels = true;    // texels carry true part ids (false for imported assets)
  double bounding_radius = 0;  // max distance of a vertex from the origin, object units
};

}  // namespace svg360
