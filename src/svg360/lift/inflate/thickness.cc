// Half-thickness fields over a body's grid (lift_internal.h).
#include "svg360/lift/inflate/lift_internal.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360::lift_internal {

namespace {

float SoftCap(float z, float cap) { return cap > 0 ? cap * std::tanh(z / cap) : z; }

// Step 3, inflate: 4h - sum(h_n) = 4 spacing^2 with h = 0 on the boundary. An outside neighbour
// at fraction t contributes the linear extrapolation through h = 0 at the true contour (ghost
// value h (1 - 1/t)), which keeps the matrix symmetric positive definite; z = kappa sqrt(h),
// softly capped.
std::vector<float> InflatedHalfThickness(const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing,
                                         double spacing, double kappa, float cap) {
  const int m = static_cast<int>(grid.inside_points.size());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(size_t(m) * 5);
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    double diag = 0;
    for (int d = 0; d < 4; ++d) {
      if (grid.Inside(gi + kDx[d], gj + kDy[d])) {
        diag += 1;
        triplets.emplace_back(u, grid.unknown[grid.Index(gi + kDx[d], gj + kDy[d])], -1.0);
      } else {
        diag += 1.0 / crossing[u][d];
      }
    }
    triplets.emplace_back(u, u, diag);
  }
  Eigen::SparseMatrix<double> A(m, m);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  CheckInvariant(solver.info() == Eigen::Success, "inflation matrix is not positive definite");
  const Eigen::VectorXd h = solver.solve(Eigen::VectorXd::Constant(m, 4.0 * spacing * spacing));
  std::vector<float> half(m);
  for (int u = 0; u < m; ++u) half[u] = SoftCap(float(kappa * std::sqrt(std::max(0.0, h[u]))), cap);
  return half;
}

// Step 3, revolve: every grid row of the body is the silhouette of a circle about the row's
// centre, so a point at distance x from the centre of a row of half-width r is sqrt(r^2 - x^2)
// deep. Row ends come from the sub-pixel contour crossings. With `per_run`, each run of inside
// points along a row is its own circle (a gate's two posts stay two posts).
std::vector<float> RevolvedHalfThickness(const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing, int g,
                                         int size, bool per_run) {
  const int m = static_cast<int>(grid.inside_points.size());
  // Key: grid row, and with per_run the column where the run starts.
  std::map<std::pair<int, int>, std::pair<double, double>> extent;  // -> (left, right) in pixels
  std::vector<std::pair<int, int>> key(m);
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    int start = gi;
    if (per_run) {
      const int left = grid.inside_points[u] - 1;  // inside points are stored row by row
      start = (u > 0 && grid.Inside(gi - 1, gj) && grid.inside_points[u - 1] == left) ? key[u - 1].second : gi;
    }
    key[u] = {gj, per_run ? start : 0};
    const double x = gi * g + 0.5;
    auto [it, fresh] = extent.emplace(key[u], std::make_pair(1e300, -1e300));
    it->second.first = std::min(it->second.first, x - (grid.Inside(gi - 1, gj) ? 0.0 : crossing[u][2] * g));
    it->second.second = std::max(it->second.second, x + (grid.Inside(gi + 1, gj) ? 0.0 : crossing[u][0] * g));
  }
  std::vector<float> half(m);
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w;
    const auto [left, right] = extent[key[u]];
    const double centre = 0.5 * (left + right), radius = 0.5 * (right - left), x = gi * g + 0.5 - centre;
    half[u] = float(std::sqrt(std::max(0.0, radius * radius - x * x)) / size);
  }
  return half;
}

// Extrude: a slab of half thickness `slab_half` with a smoothstep bevel `bevel` x its
// thickness wide. With `thin_radius` > 0 (the object model's boxes), parts of the outline no
// disc of that radius (object units) fits in (a gun barrel, a pedestal, legs) are not given the
// box's depth: they are as deep as they are wide (a ridge of half thickness = distance to the
// outline), so a tank's gun stays a rod instead of a blade across the whole box.
std::vector<float> ExtrudedHalfThickness(const BodyGrid& grid, double spacing, float slab_half, double bevel,
                                         double thin_radius = 0) {
  cv::Mat inside(grid.h, grid.w, CV_8U, cv::Scalar(0));
  for (int idx : grid.inside_points) inside.at<uint8_t>(idx / grid.w, idx % grid.w) = 255;
  cv::Mat distance;  // grid cells to the nearest outside point
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Mat bulk = inside;
  const int r = static_cast<int>(std::lround(thin_radius / spacing));
  if (r >= 1) {
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
    cv::morphologyEx(inside, bulk, cv::MORPH_OPEN, disc, {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  }
  const double width = bevel * 2.0 * slab_half;
  std::vector<float> half(grid.inside_points.size());
  for (size_t u = 0; u < half.size(); ++u) {
    const int idx = grid.inside_points[u], y = idx / grid.w, x = idx % grid.w;
    const double d = std::max(0.0, (distance.at<float>(y, x) - 0.5) * spacing);
    const double t = width > 0 ? std::min(1.0, d / width) : 1.0;
    const double box = slab_half * (width > 0 ? t * t * (3 - 2 * t) : 1.0);
    half[u] = float(bulk.at<uint8_t>(y, x) ? box : std::min(box, d + 0.5 * spacing));
  }
  return half;
}

// 1-D lower envelope of parabolas (Felzenszwalb & Huttenlocher, "Distance transforms of sampled
// functions", 2012, algorithm DT(f)): d(p) = min_q (p - q)^2 + f(q), in place over `f`.
void LowerEnvelope1d(std::vector<double>& f) {
  const int n = static_cast<int>(f.size());
  std::vector<int> v(n);
  std::vector<double> z(n + 1), d(n);
  int k = 0;
  v[0] = 0;
  z[0] = -1e300;
  z[1] = 1e300;
  for (int q = 1; q < n; ++q) {
    double s;
    while (true) {
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k]) {  // k == 0 and the new parabola is lower everywhere
      v[0] = q;
      z[1] = 1e300;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = 1e300;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
  }
  f = d;
}

}  // namespace

float EdgeCrossing(const LayerSampler& alpha, int px, int py, int d, int g) {
  float prev = alpha(px, py);
  for (int k = 1; k <= g; ++k) {
    const float cur = alpha(px + kDx[d] * k, py + kDy[d] * k);
    if (cur < 0.5f) {
      const float frac = (prev - 0.5f) / std::max(1e-6f, prev - cur);
      return std::clamp((k - 1 + frac) / g, 1e-3f, 1.f);
    }
    prev = cur;
  }
  return 1.f;
}

BodyGrid GridOver(const cv::Rect& roi, const LayerSampler& sample, int g) {
  BodyGrid grid;
  grid.i0 = roi.x / g - 1;
  grid.j0 = roi.y / g - 1;
  grid.w = (roi.x + roi.width) / g + 2 - grid.i0;
  grid.h = (roi.y + roi.height) / g + 2 - grid.j0;
  grid.alpha.assign(size_t(grid.w) * grid.h, 0.f);
  grid.unknown.assign(size_t(grid.w) * grid.h, -1);
  for (int j = grid.j0 + 1; j < grid.j0 + grid.h - 1; ++j) {
    for (int ii = grid.i0 + 1; ii < grid.i0 + grid.w - 1; ++ii) {
      const float a = sample(ii * g, j * g);
      const int idx = grid.Index(ii, j);
      grid.alpha[idx] = a;
      if (a >= 0.5f) {
        grid.unknown[idx] = static_cast<int>(grid.inside_points.size());
        grid.inside_points.push_back(idx);
      }
    }
  }
  return grid;
}

std::vector<std::array<float, 4>> ContourCrossings(const BodyGrid& grid, const LayerSampler& sample, int g) {
  std::vector<std::array<float, 4>> crossing(grid.inside_points.size());
  for (size_t u = 0; u < crossing.size(); ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    for (int d = 0; d < 4; ++d)
      crossing[u][d] = grid.Inside(gi + kDx[d], gj + kDy[d]) ? 1.f : EdgeCrossing(sample, gi * g, gj * g, d, g);
  }
  return crossing;
}

std::vector<float> RoundHalfThickness(const BodyGrid& grid, double spacing) {
  cv::Mat inside(grid.h, grid.w, CV_8U, cv::Scalar(0));
  for (int idx : grid.inside_points) inside.at<uint8_t>(idx / grid.w, idx % grid.w) = 255;
  cv::Mat distance;  // grid cells to the nearest outside point; the outline lies ~half a cell nearer
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  constexpr double kOutside = 1e12;
  std::vector<double> f(size_t(grid.w) * grid.h, kOutside);
  for (int idx : grid.inside_points) {
    const double d = std::max(0.5, distance.at<float>(idx / grid.w, idx % grid.w) - 0.5);
    f[idx] = -d * d;
  }
  std::vector<double> line;
  for (int x = 0; x < grid.w; ++x) {  // columns, then rows
    line.resize(grid.h);
    for (int y = 0; y < grid.h; ++y) line[y] = f[size_t(y) * grid.w + x];
    LowerEnvelope1d(line);
    for (int y = 0; y < grid.h; ++y) f[size_t(y) * grid.w + x] = line[y];
  }
  for (int y = 0; y < grid.h; ++y) {
    line.assign(f.begin() + size_t(y) * grid.w, f.begin() + size_t(y + 1) * grid.w);
    LowerEnvelope1d(line);
    std::copy(line.begin(), line.end(), f.begin() + size_t(y) * grid.w);
  }
  std::vector<float> half(grid.inside_points.size());
  for (size_t u = 0; u < half.size(); ++u) half[u] = float(std::sqrt(std::max(0.0, -f[grid.inside_points[u]])) * spacing);
  return half;
}

std::vector<float> HalfThickness(ShapePrior shape, const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing,
                                 const LiftFrame& frame, const InflateOptions& options, float cap, float slab_half,
                                 bool object, double thin_radius) {
  switch (shape) {
    case ShapePrior::kRound: return RoundHalfThickness(grid, frame.spacing);
    case ShapePrior::kRevolve: return RevolvedHalfThickness(grid, crossing, frame.g, frame.size, object);
    case ShapePrior::kExtrude:
      return object ? ExtrudedHalfThickness(grid, frame.spacing, slab_half, options.box_bevel, thin_radius * slab_half)
                    : ExtrudedHalfThickness(grid, frame.spacing, slab_half, options.bevel);
    default: return InflatedHalfThickness(grid, crossing, frame.spacing, options.depth, cap);
  }
}

float MaxOf(const std::vector<float>& v) { return v.empty() ? 0.f : *std::max_element(v.begin(), v.end()); }

}  // namespace svg360::lift_internal
