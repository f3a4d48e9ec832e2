#include "svg360/lift/asset.h"

#include <algorithm>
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

double BoundingRadius(const Asset3D& asset) {
  double r = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions) r = std::max(r, double(p.norm()));
  const GaussianCloud& g = asset.gaussians;
  for (size_t i = 0; i < g.size(); ++i) r = std::max(r, double(g.positions[i].norm() + 3 * g.scales[i].maxCoeff()));
  return r;
}

FrameMode ParseFrameMode(const std::string& text) {
  if (text == "fit") return FrameMode::kFit;
  if (text == "input") return FrameMode::kInput;
  throw InputError("--frame: expected 'fit' or 'input', got '" + text + "'");
}
std::string ToString(FrameMode mode) { return mode == FrameMode::kFit ? "fit" : "input"; }

CanvasTransform ViewFrameTransform(const CanvasTransform& input, const Asset3D& asset) {
  // view pixel = center + k (input pixel - input_center), with k = scale / size.
  const double k = asset.scale / asset.size;
  CanvasTransform out = input;
  out.scale = input.scale * k;
  out.offset_x = asset.center.x() + k * (input.offset_x - asset.input_center.x());
  out.offset_y = asset.center.y() + k * (input.offset_y - asset.input_center.y());
  return out;
}

void FitFrame(Asset3D& asset, FrameMode mode) {
  asset.scale = asset.size;
  asset.center = asset.input_center;
  if (mode == FrameMode::kInput) return;
  // Centred frame; the bounding sphere (radius R about the origin) must fit in half the side,
  // with one pixel to spare for antialiasing.
  asset.center = {asset.size / 2.0, asset.size / 2.0};
  const double half = 0.5 - 1.0 / asset.size;
  if (asset.bounding_radius > half) asset.scale = asset.size * half / asset.bounding_radius;
}

}  // namespace svg360
