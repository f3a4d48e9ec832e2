#include "svg360/lift/asset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "svg360/util/error.h"

namespace svg360 {

int64_t Mesh::CountNonManifoldEdges() const {
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(faces.size() * 3);
  for (const Eigen::Vector3i& f : faces) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = f[k], b = f[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      uses[(uint64_t(a) << 32) | b]++;
    }
  }
  return std::count_if(uses.begin(), uses.end(), [](const auto& kv) { return kv.second != 2; });
}

void GaussianCloud::Transform(const Eigen::Matrix3f& rotation, float scale, const Eigen::Vector3f& offset) {
  const Eigen::Quaternionf q(rotation);
  for (size_t i = 0; i < positions.size(); ++i) {
    positions[i] = rotation * positions[i] * scale + offset;
    scales[i] *= scale;
    rotations[i] = (q * rotations[i]).normalized();
  }
  // A direction d in the new frame was rotation^T d in the old one.
  sh_frame = sh_frame * rotation.transpose();
}

bool IsGaussianAsset(const Asset3D& asset) { return asset.gaussians.size() > 0; }

bool HasSeeThroughParts(const Asset3D& asset) {
  for (const BodyTexture& body : asset.bodies)
    if (!body.front_under_labels.empty() || body.fades) return true;
  return false;
}

Asset3D UnderSeeThroughParts(const Asset3D& asset) {
  Asset3D under = asset;
  for (BodyTexture& body : under.bodies) {
    if (!body.front_under_labels.empty()) body.front_labels = body.front_under_labels;
    if (!body.back_under_labels.empty()) body.back_labels = body.back_under_labels;
    const size_t label = size_t(body.part_label);
    if (body.fades && label < under.part_opacity.size()) under.part_opacity[label] = 0.f;  // shows nothing
  }
  return under;
}

double BoundingRadius(const Asset3D& asset) {
  double r = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions) r = std::max(r, double(p.norm()));
  const GaussianCloud& g = asset.gaussians;
  for (size_t i = 0; i < g.size(); ++i) r = std::max(r, double(g.positions[i].norm() + 3 * g.scales[i].maxCoeff()));
  return r;
}

CanvasTransform ViewFrameTransform(const CanvasTransform& input, const Asset3D& asset) {
  // view pixel = center + k (input pixel - input_center), with k = scale / size.
  const double k = asset.scale / asset.size;
  CanvasTransform out = input;
  out.size = asset.view_size;
  out.scale = input.scale * k;
  out.offset_x = asset.center.x() + k * (input.offset_x - asset.input_center.x());
  out.offset_y = asset.center.y() + k * (input.offset_y - asset.input_center.y());
  return out;
}

double ProjectedHalfExtent(const Asset3D& asset, const std::vector<ViewAngle>& views, double scale,
                           const Eigen::Vector2d& origin_from_centre) {
  // Orthographic views: a point's image is its dot products with the camera's right and up
  // axes, scaled, plus the origin's image position.
  const GaussianCloud& g = asset.gaussians;
  const double ox = origin_from_centre.x(), oy = origin_from_centre.y();
  double half = 0;
  for (const ViewAngle& view : views) {
    const Eigen::Matrix3d axes = Camera(view, 1, 1, 0, 0).axes();
    const Eigen::Vector3f right = axes.col(0).cast<float>(), up = axes.col(1).cast<float>();
    auto reach = [&](const Eigen::Vector3f& p, double radius) {
      const double x = p.dot(right), y = -p.dot(up);
      half = std::max({half, std::abs(ox + scale * (x - radius)), std::abs(ox + scale * (x + radius)),
                       std::abs(oy + scale * (y - radius)), std::abs(oy + scale * (y + radius))});
    };
    // A vertex has no radius, and |o + scale x| is largest at the smallest or the largest x
    // (rounding keeps o + scale x monotonic in x): the vertices' extremes give the same maximum as
    // every vertex (a loop of plain minima and maxima, where reach per vertex and view was 0.5 %
    // of a run).
    if (!asset.mesh.positions.empty()) {
      double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
      for (const Eigen::Vector3f& p : asset.mesh.positions) {
        const double x = p.dot(right), y = -p.dot(up);
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
      half = std::max({half, std::abs(ox + scale * x0), std::abs(ox + scale * x1), std::abs(oy + scale * y0),
                       std::abs(oy + scale * y1)});
    }
    for (size_t i = 0; i < g.size(); ++i) reach(g.positions[i], 3 * g.scales[i].maxCoeff());
  }
  return half;
}

void FitFrame(Asset3D& asset, FrameMode mode, const std::vector<ViewAngle>& views) {
  asset.view_size = asset.size;
  asset.scale = asset.size;
  asset.center = asset.input_center;
  switch (mode) {
    case FrameMode::kInput: return;
    case FrameMode::kCanvas: {
      CheckInvariant(!views.empty(), "FitFrame(kCanvas) needs the grid");
      // The input canvas is the square [0, size]^2 about (size / 2, size / 2). Grow it by the
      // same number of whole pixels on every side, so that the input raster's pixel grid stays
      // the views' grid, until the farthest projection has a pixel to spare for antialiasing.
      const Eigen::Vector2d canvas_centre(asset.size / 2.0, asset.size / 2.0);
      const double half = ProjectedHalfExtent(asset, views, asset.scale, asset.input_center - canvas_centre);
      const int grow = std::max(0, static_cast<int>(std::ceil(half + 1.0 - asset.size / 2.0)));
      asset.view_size = std::min(kMaxViewSize, asset.size + 2 * grow);
      const double shift = (asset.view_size - asset.size) / 2.0;
      asset.center = asset.input_center + Eigen::Vector2d(shift, shift);
      return;
    }
    case FrameMode::kFit: {
      // Centred frame; the bounding sphere (radius R about the origin) must fit in half the
      // side, with one pixel to spare for antialiasing.
      asset.center = {asset.size / 2.0, asset.size / 2.0};
      const double half = 0.5 - 1.0 / asset.size;
      if (asset.bounding_radius > half) asset.scale = asset.size * half / asset.bounding_radius;
      return;
    }
  }
}

}  // namespace svg360
