#include "svg360/render/surface_reader.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <limits>

namespace svg360 {

namespace raster {

cv::Vec4f SampleMaterialTexture(const MeshMaterial& m, float u, float v) {
  const cv::Mat& t = m.texture;
  const auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const float fx = u * t.cols - 0.5f, fy = v * t.rows - 0.5f;
  if (m.nearest_filter) {
    const cv::Vec4b c = t.at<cv::Vec4b>(wrap(int(std::floor(fy + 0.5f)), t.rows), wrap(int(std::floor(fx + 0.5f)), t.cols));
    return cv::Vec4f(c[0], c[1], c[2], c[3]) / 255.f;
  }
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  cv::Vec4f sum(0, 0, 0, 0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const cv::Vec4b c = t.at<cv::Vec4b>(wrap(y0 + dy, t.rows), wrap(x0 + dx, t.cols));
      const float w = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
      sum += cv::Vec4f(c[0], c[1], c[2], c[3]) * w;
    }
  return sum / 255.f;
}

}  // namespace raster

namespace {

using raster::PackTexel;

// The value (PackTexel) face f of our bodies shows at every sample, or 0 where it shows several.
uint64_t FaceTexelValue(const Asset3D& asset, size_t f) {
  const Mesh& mesh = asset.mesh;
  const BodyTexture& body = asset.bodies[size_t(mesh.face_body[f])];
  const bool back = mesh.face_back[f];
  const cv::Mat& rgba = back ? body.back_rgba : body.front_rgba;
  const cv::Mat& labels = back ? body.back_labels : body.front_labels;
  if (rgba.empty()) return 0;
  // The texels a sample of the face can read (SurfaceReader's plane, floored and clamped into
  // the texture): within its texture triangle's box, widened by half a texel for rounding.
  float u0 = std::numeric_limits<float>::max(), u1 = -u0, v0 = u0, v1 = -u0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2f& uv = mesh.uvs[size_t(mesh.faces[f][k])];
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  }
  const cv::Rect& roi = body.roi;
  const auto column = [&](double u) { return std::clamp(FloorIndex(u) - roi.x, 0, roi.width - 1); };
  const auto row = [&](double v) { return std::clamp(FloorIndex(v) - roi.y, 0, roi.height - 1); };
  const int x0 = column(u0 - 0.5), x1 = column(u1 + 0.5), y0 = row(v0 - 0.5), y1 = row(v1 + 0.5);
  const cv::Vec4b value = rgba.at<cv::Vec4b>(y0, x0);
  const uint16_t label = labels.at<uint16_t>(y0, x0);
  for (int y = y0; y <= y1; ++y) {
    const cv::Vec4b* c = rgba.ptr<cv::Vec4b>(y);
    const uint16_t* l = labels.ptr<uint16_t>(y);
    for (int x = x0; x <= x1; ++x)
      if (c[x] != value || l[x] != label) return 0;
  }
  return PackTexel(value, label);
}

}  // namespace

FaceTexels SolidFaceTexels(const Asset3D& asset) {
  const Mesh& mesh = asset.mesh;
  FaceTexels out;
  out.value.assign(mesh.faces.size(), 0);
  // The largest part id a sample can show: the bodies' label textures', or the materials'.
  for (const BodyTexture& body : asset.bodies)
    for (const cv::Mat* labels : {&body.front_labels, &body.back_labels})
      if (!labels->empty()) {
        double high = 0;
        cv::minMaxLoc(*labels, nullptr, &high);
        out.max_label = std::max(out.max_label, int(high));
      }
  for (const MeshMaterial& m : asset.materials) out.max_label = std::max(out.max_label, m.part_label > 0 ? m.part_label : 1);
  if (asset.bodies.empty()) return out;  // imported: materials, read per sample
  // Face by face, each writing its own value: in parallel, as it runs before the views start
  // (0.25 % of the dev set's CPU time, all of it on one thread while the other waited).
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.faces.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t f = range.begin(); f < range.end(); ++f) out.value[f] = FaceTexelValue(asset, f);
  });
  out.distinct = out.value;
  std::sort(out.distinct.begin(), out.distinct.end());
  out.distinct.erase(std::unique(out.distinct.begin(), out.distinct.end()), out.distinct.end());
  if (!out.distinct.empty() && out.distinct.front() == 0) out.distinct.erase(out.distinct.begin());
  out.index.assign(mesh.faces.size(), 0);
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    if (out.value[f])
      out.index[f] = uint32_t(std::lower_bound(out.distinct.begin(), out.distinct.end(), out.value[f]) - out.distinct.begin());
  return out;
}

}  // namespace svg360
