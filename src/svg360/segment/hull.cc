// Depth for views that come without it: the visual hull carved from every view's silhouette
// (Laurentini, "The visual hull concept for silhouette-based image understanding", 1994), rendered
// back into each view. With it the geometric read of SVG360 §3.2 works on a folder of renders
// that has cameras but no depth.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "svg360/segment/segment.h"
#include "svg360/segment/segment_internal.h"
#include "svg360/util/error.h"

namespace svg360 {

HullDepth CarveHullDepth(const std::vector<SegmentView>& views, int resolution) {
  CheckInvariant(!views.empty() && resolution >= 16 && resolution <= 1024, "CarveHullDepth: bad views or resolution");
  // Every camera orbits the object origin: the object lies within the largest distance of any
  // silhouette pixel from its view's image of the origin.
  std::vector<cv::Mat> silhouettes;
  double radius = 0;
  for (const SegmentView& v : views) {
    cv::Mat alpha;
    cv::extractChannel(v.rgba, alpha, 3);
    silhouettes.push_back(alpha >= 128);
    for (int y = 0; y < alpha.rows; ++y)
      for (int x = 0; x < alpha.cols; ++x)
        if (alpha.at<uint8_t>(y, x) >= 128)
          radius = std::max(radius, std::hypot(x + 0.5 - v.camera.center_x(), y + 0.5 - v.camera.center_y()) / v.camera.scale());
  }
  HullDepth out;
  out.depth.resize(views.size());
  if (radius == 0) {
    for (size_t i = 0; i < views.size(); ++i) out.depth[i] = cv::Mat(views[i].rgba.size(), CV_32F, cv::Scalar(INFINITY));
    return out;
  }
  const int n = resolution;
  const double voxel = 2 * (radius * 1.02) / n;
  const double origin = -radius * 1.02;
  auto centre = [&](int i) { return origin + (i + 0.5) * voxel; };
  // Carve: a voxel stays where every view's silhouette covers its centre. The view that
  // rejected the last voxel is tried first (neighbours tend to fall outside the same view).
  std::vector<uint8_t> inside(size_t(n) * n * n, 0);
  tbb::parallel_for(0, n, [&](int k) {
    size_t first = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p(centre(i), centre(j), centre(k));
        bool keep = true;
        for (size_t t = 0; t < views.size() && keep; ++t) {
          const size_t v = (first + t) % views.size();
          const Eigen::Vector3d q = views[v].camera.Project(p);
          const int x = int(std::floor(q.x())), y = int(std::floor(q.y()));
          const cv::Mat& s = silhouettes[v];
          if (x < 0 || y < 0 || x >= s.cols || y >= s.rows || !s.at<uint8_t>(y, x)) {
            keep = false;
            first = v;
          }
        }
        inside[(size_t(k) * n + j) * n + i] = keep;
      }
  });
  // The surface voxels: inside, with a 6-neighbour outside.
  auto at = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n && inside[(size_t(k) * n + j) * n + i];
  };
  std::vector<Eigen::Vector3d> surface;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (at(i, j, k) && !(at(i - 1, j, k) && at(i + 1, j, k) && at(i, j - 1, k) && at(i, j + 1, k) && at(i, j, k - 1) &&
                             at(i, j, k + 1)))
          surface.push_back({centre(i), centre(j), centre(k)});
  out.voxels = static_cast<int64_t>(std::count(inside.begin(), inside.end(), uint8_t(1)));
  out.surface_voxels = static_cast<int64_t>(surface.size());
  out.voxel_size = voxel;
  // Render: each surface voxel covers the square its cube's projection fits in (half side
  // sqrt(3)/2 voxel), nearest depth wins; only silhouette pixels keep a depth.
  tbb::parallel_for(size_t(0), views.size(), [&](size_t v) {
    const Camera& camera = views[v].camera;
    cv::Mat depth(views[v].rgba.size(), CV_32F, cv::Scalar(INFINITY));
    const double half = 0.87 * voxel * camera.scale();
    for (const Eigen::Vector3d& p : surface) {
      const Eigen::Vector3d q = camera.Project(p);
      const int x0 = std::max(0, int(std::floor(q.x() - half))), x1 = std::min(depth.cols - 1, int(std::floor(q.x() + half)));
      const int y0 = std::max(0, int(std::floor(q.y() - half))), y1 = std::min(depth.rows - 1, int(std::floor(q.y() + half)));
      const float z = float(q.z());
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          float& d = depth.at<float>(y, x);
          if (z < d) d = z;
        }
    }
    // Foreground pixels no voxel reached (a silhouette thinner than a voxel) take the nearest
    // hull depth; background stays +inf.
    const cv::Mat& s = silhouettes[v];
    const cv::Mat reached = (depth < INFINITY) & s;
    depth.setTo(INFINITY, ~s);
    const cv::Mat missing = s & ~reached;
    segment_internal::CopyFromNearest<float>(depth, reached, missing);
    out.depth[v] = depth;
  });
  return out;
}

}  // namespace svg360
