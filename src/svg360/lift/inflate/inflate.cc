#include "svg360/lift/inflate/inflate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <algorithm>
#include <array>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360 {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr float kNoSurface = -std::numeric_limits<float>::infinity();
// Grid neighbour directions in the order right, down, left, up (image coordinates).
constexpr int kDx[4] = {1, 0, -1, 0};
constexpr int kDy[4] = {0, 1, 0, -1};
// Corners of a grid cell in walking order (right, down, left, up between them): walking from
// corner k to corner k + 1 goes in direction k.
constexpr int kCornerDx[4] = {0, 1, 1, 0}, kCornerDy[4] = {0, 0, 1, 1};

// One body's grid: points (i, j) of the global grid (pixel (g*i, g*j), continuous position
// (g*i + 0.5, g*j + 0.5)) over the body's bounding box plus a margin of one outside point.
struct BodyGrid {
  int i0 = 0, j0 = 0, w = 0, h = 0;  // region in global grid indices
  std::vector<float> alpha;          // normalised alpha (layer alpha / its peak) at each point
  std::vector<int> unknown;          // index of the point among inside points, -1 outside
  std::vector<int> inside_points;    // region index of every inside point
  int Index(int i, int j) const { return (j - j0) * w + (i - i0); }
  bool Contains(int i, int j) const { return i >= i0 && j >= j0 && i < i0 + w && j < j0 + h; }
  bool Inside(int i, int j) const { return Contains(i, j) && unknown[Index(i, j)] >= 0; }
};

class LayerSampler {
 public:
  LayerSampler(const Layer& layer) : layer_(layer) {
    cv::Mat alpha;
    cv::extractChannel(layer.rgba, alpha, 3);
    double peak = 0;
    cv::minMaxLoc(alpha, nullptr, &peak);
    inv_peak_ = peak > 0 ? 1.f / float(peak) : 0.f;
  }
  // Normalised alpha of pixel (x, y); 0 outside the layer.
  float operator()(int x, int y) const {
    if (!layer_.roi.contains({x, y})) return 0.f;
    return std::min(1.f, layer_.rgba.at<cv::Vec4b>(y - layer_.roi.y, x - layer_.roi.x)[3] * inv_peak_);
  }

 private:
  const Layer& layer_;
  float inv_peak_ = 0;
};

// Fraction t in (0, 1] of the way from inside point p to its outside neighbour in direction d
// where the alpha crosses 0.5, interpolated linearly between the pixels along the grid edge.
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

// Step 3, extrude: a slab of half thickness `slab_half`, rising to it over a bevel of
// `bevel` x thickness from the contour (smoothstep), or at once with bevel 0.
// Object-model boxes: a part of the outline narrower than a disc of this fraction of the box's
// half depth is a thin part (see ExtrudedHalfThickness). 0.2: on gt3d the tanks went from
// 0.847 / 0.675 and 0.813 / 0.757 (IoU / colour, no thin parts) to 0.852 / 0.701 and
// 0.826 / 0.790, the seven frontal boxes unchanged; 0.35 cut into the tanks' turrets (0.830,
// 0.777).
constexpr double kThinPartRadius = 0.2;
// The same for a box seen from the front. 0.35: a torii gate's posts and tie beam (a tenth of its
// width) stay rods instead of slabs across the whole box, where 0.2 made the gate a red block;
// on gt3d's seven frontal boxes it moved the mean IoU from 0.852 to 0.850 (sink 0.763 -> 0.777,
// bell tower 0.863 -> 0.851); 0.5 cost 0.005.
constexpr double kFrontThinPartRadius = 0.35;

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

// A convex polygon of the front sheet (walk order) and its twin on the back sheet, fan-triangulated.
void AppendFan(Mesh& mesh, const std::vector<int>& front, const std::vector<int>& back, int body_index) {
  for (size_t k = 1; k + 1 < front.size(); ++k) {
    mesh.faces.emplace_back(front[0], front[k], front[k + 1]);
    mesh.face_back.push_back(0);
    mesh.face_body.push_back(body_index);
    mesh.faces.emplace_back(back[0], back[k + 1], back[k]);
    mesh.face_back.push_back(1);
    mesh.face_body.push_back(body_index);
  }
}

// A convex polygon (walk order) on one sheet, fan-triangulated: the front sheet (0) counter-
// clockwise seen from the front, the back sheet (1) reversed.
void AppendSheet(Mesh& mesh, const std::vector<int>& polygon, int sheet, int body_index) {
  for (size_t k = 1; k + 1 < polygon.size(); ++k) {
    if (sheet == 0) {
      mesh.faces.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
    } else {
      mesh.faces.emplace_back(polygon[0], polygon[k + 1], polygon[k]);
    }
    mesh.face_back.push_back(uint8_t(sheet));
    mesh.face_body.push_back(body_index);
  }
}

void CheckTriangleLimit(const Drawing& drawing, const Mesh& mesh, const InflateOptions& options) {
  if (static_cast<int64_t>(mesh.faces.size()) > options.max_triangles) {
    throw InputError(drawing.doc.source + ": the lifted mesh needs more than " + std::to_string(options.max_triangles) +
                     " triangles (limit --max-triangles; a coarser --grid-px or smaller --size helps)");
  }
}

}  // namespace

void InflateOptions::Check() const {
  CheckOption(depth > 0 && depth <= 10, "--depth", "must be in (0, 10]");
  CheckOption(max_half_thickness > 0 && max_half_thickness <= 1, "--max-thickness", "must be in (0, 1]");
  CheckOption(decal_inside > 0.5 && decal_inside <= 1, "--decal-inside", "must be in (0.5, 1]");
  CheckOption(grid_px >= 0 && grid_px <= 16, "--grid-px", "must be 0 (auto) to 16");
  CheckOption(merge_tolerance_px >= 0 && merge_tolerance_px <= 8, "--merge-tolerance", "must be in [0, 8] pixels");
  CheckOption(max_triangles > 0, "--max-triangles", "must be positive");
  CheckOption(thickness > 0 && thickness <= 1, "--thickness", "must be in (0, 1]");
  CheckOption(bevel >= 0 && bevel <= 1, "--bevel", "must be in [0, 1]");
  CheckOption(box_depth > 0 && box_depth <= 4, "--box-depth", "must be in (0, 4]");
  CheckOption(box_bevel >= 0 && box_bevel <= 1, "--box-bevel", "must be in [0, 1]");
  CheckOption(max_side_area >= 0 && max_side_area <= 4, "--max-side-area", "must be in [0, 4] (0 = no cap)");
  CheckOption(profile_box_depth > 0 && profile_box_depth <= 4, "--profile-box-depth", "must be in (0, 4]");
  CheckOption(profile_box_bevel >= 0 && profile_box_bevel <= 1, "--profile-box-bevel", "must be in [0, 1]");
  for (const auto& [id, shape] : part_shapes)
    CheckOption(shape != ShapePrior::kAuto, "--part-shape", "a part takes inflate, revolve or extrude, not auto (" + id + ")");
}

nlohmann::json InflateOptions::ToJson() const {
  return {{"depth", depth},
          {"max_half_thickness", max_half_thickness},
          {"decal_inside", decal_inside},
          {"grid_px", grid_px},
          {"merge_tolerance_px", merge_tolerance_px},
          {"back", ToString(back)},
          {"depth_model", ToString(depth_model)},
          {"box_depth", box_depth},
          {"box_bevel", box_bevel},
          {"max_side_area", max_side_area},
          {"profile_box_depth", profile_box_depth},
          {"profile_box_bevel", profile_box_bevel},
          {"far_side_twins", far_side_twins},
          {"shape", ToString(shape)},
          {"part_shapes", [&] {
             nlohmann::json j = nlohmann::json::object();
             for (const auto& [id, s] : part_shapes) j[id] = ToString(s);
             return j;
           }()},
          {"thickness", thickness},
          {"bevel", bevel}};
}

nlohmann::json LiftReport::ToJson() const {
  nlohmann::json parts_json = nlohmann::json::array();
  for (const Entry& e : parts) {
    nlohmann::json j = {{"label", e.label}, {"role", e.role}};
    if (e.role == "decal") j["on"] = e.parent;
    if (e.role == "body") {
      j["shape"] = ToString(e.shape);
      j["triangles"] = e.triangles;
      j["max_half_thickness"] = e.max_half_thickness;
    }
    parts_json.push_back(j);
  }
  return {{"depth_model", ToString(depth_model)},
          {"far_side_twins", far_side_twins},
          {"shape", ToString(shape)},
          {"shape_reason", shape_reason},
          {"cues", cues.ToJson()},
          {"side_over_front_area", side_over_front_area},
          {"side_area_scale", side_area_scale},
          {"parts", parts_json},
          {"seconds", {{"layers", seconds_layers}, {"solve", seconds_solve}, {"mesh", seconds_mesh}}}};
}

namespace {

// The lift grid shared by every body: points (i, j) at pixel (g i, g j), continuous position
// (g i + 0.5, g j + 0.5); object coordinates centred on the drawing's bounding box.
struct LiftFrame {
  int size = 0, g = 1, n = 0;  // raster side, grid spacing in pixels, grid points per side
  double spacing = 0;          // grid spacing in object units
  Eigen::Vector2d input_center{0, 0};
  Eigen::Vector2f ToObject(double u, double v) const {
    return Eigen::Vector2f(float((u - input_center.x()) / size), float((input_center.y() - v) / size));
  }
};

// Step 2: which parts are bodies, and what each body's texture carries.
struct BodyPlan {
  std::vector<int> root;                          // per part (0-based): its root body's label, 0 = a body
  std::vector<std::vector<int>> members;          // per label: the labels painted on its texture, paint order
  std::vector<std::map<int, cv::Mat>> hidden_on;  // per root: decal label -> mask (decal roi) left out there
};

BodyPlan PlanBodies(const Drawing& drawing, double decal_inside, LiftReport& rep) {
  BodyPlan plan;
  plan.root = ClassifyDecals(drawing, decal_inside);
  const std::vector<int>& root = plan.root;
  const int n = static_cast<int>(drawing.parts.size());
  plan.members.assign(n + 1, {});
  plan.hidden_on.assign(n + 1, {});
  for (int i = 0; i < n; ++i) {
    const int label = i + 1;
    plan.members[root[i] == 0 ? label : root[i]].push_back(label);
    LiftReport::Entry e;
    e.label = label;
    e.role = root[i] == 0 ? "body" : "decal";
    e.parent = root[i];
    rep.parts.push_back(e);
  }
  // A decal painted over a body that lies between it and its root in paint order (a mouth line
  // on the muzzle in front of the head it is painted on) is painted on that body too, or the
  // body would hide it in the front view. On its root it is left out where such a body covers
  // it (turning would show it twice).
  for (int d = 0; d < n; ++d) {
    if (root[d] == 0) continue;
    const Layer& decal = drawing.layers[d];
    cv::Mat covered(decal.roi.size(), CV_8U, cv::Scalar(0));
    for (int b = root[d]; b < d; ++b) {  // 0-based b: the bodies painted after the root
      if (root[b] != 0) continue;
      const Layer& body = drawing.layers[b];
      const cv::Rect both = decal.roi & body.roi;
      int shared = 0;
      cv::Mat here(decal.roi.size(), CV_8U, cv::Scalar(0));
      for (int y = both.y; y < both.y + both.height; ++y)
        for (int x = both.x; x < both.x + both.width; ++x)
          if (body.rgba.at<cv::Vec4b>(y - body.roi.y, x - body.roi.x)[3] >= 128) {
            here.at<uint8_t>(y - decal.roi.y, x - decal.roi.x) = 255;
            shared += decal.rgba.at<cv::Vec4b>(y - decal.roi.y, x - decal.roi.x)[3] >= 128;
          }
      if (shared >= 4) {
        plan.members[b + 1].push_back(d + 1);
        covered |= here;
      }
    }
    if (cv::countNonZero(covered) > 0) plan.hidden_on[root[d]][d + 1] = covered;
  }
  for (std::vector<int>& m : plan.members) std::sort(m.begin(), m.end());  // paint order
  return plan;
}

// Step 1 on the lift grid: the points of `sample`'s layer (alpha >= 0.5) over `roi` plus a
// margin of one outside point, and the sub-pixel contour crossing of each inside point.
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

// Crossing fraction per inside point and direction (1 where the neighbour is inside).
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

// Step 3, round (issue 16): the union of the outline's inscribed balls, so every cross-section
// is a circle: a tube (leg, neck, torso seen in profile) is as deep as it is wide and a disk
// becomes a sphere. Poisson inflation makes a strip sqrt(2) times deeper than wide, which is
// what made profiles 1.1-1.4x too fat. With D the distance to the outline,
// z(p)^2 = max_q D(q)^2 - |p - q|^2 = -min_q (|p - q|^2 - D(q)^2), a separable lower envelope.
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

// Step 3 dispatch: the half thickness of every inside point of `grid` under `shape`.
// `slab_half`: extrude's half thickness (object units). `object`: the whole object's surface
// (revolve per row run, the box's own bevel) rather than one body's.
std::vector<float> HalfThickness(ShapePrior shape, const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing,
                                 const LiftFrame& frame, const InflateOptions& options, float cap, float slab_half,
                                 bool object, double thin_radius = kThinPartRadius) {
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

// ---------------------------------------------------------------------------------------------
// Depth model "parts" (today's lift before issue 16): every body inflated on its own mask, its
// mid-surface attached to the front of the bodies painted before it.

// Step 4: mid-surface attached to the front of earlier bodies where they overlap (Dirichlet),
// harmonic elsewhere (Neumann at the contour); 0 when nothing is beneath. Revolved bodies stay
// coaxial, pushed forward only where the drawing puts them in front.
std::vector<float> AttachMidSurface(const BodyGrid& grid, const std::vector<float>& half, ShapePrior shape,
                                    const std::vector<float>& front_so_far, int grid_n) {
  const int m = static_cast<int>(grid.inside_points.size());
  std::vector<float> mid(m, 0.f);
  std::vector<int> free_index(m, -1);
  int constrained = 0, free_count = 0;
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    const bool on_grid = gi >= 0 && gj >= 0 && gi < grid_n && gj < grid_n;
    const float beneath = on_grid ? front_so_far[size_t(gj) * grid_n + gi] : kNoSurface;
    if (shape == ShapePrior::kRevolve) {
      mid[u] = beneath == kNoSurface ? 0.f : std::max(0.f, beneath - half[u]);
    } else if (beneath != kNoSurface) {
      mid[u] = beneath;
      ++constrained;
    } else {
      free_index[u] = free_count++;
    }
  }
  if (shape == ShapePrior::kRevolve || constrained == 0 || free_count == 0) return mid;
  std::vector<Eigen::Triplet<double>> lt;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free_count);
  for (int u = 0; u < m; ++u) {
    const int f = free_index[u];
    if (f < 0) continue;
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    double diag = 1e-6;  // regularises parts of the body that touch nothing beneath (mid = 0)
    for (int d = 0; d < 4; ++d) {
      if (!grid.Inside(gi + kDx[d], gj + kDy[d])) continue;
      const int v = grid.unknown[grid.Index(gi + kDx[d], gj + kDy[d])];
      diag += 1;
      if (free_index[v] >= 0) {
        lt.emplace_back(f, free_index[v], -1.0);
      } else {
        rhs[f] += mid[v];
      }
    }
    lt.emplace_back(f, f, diag);
  }
  Eigen::SparseMatrix<double> L(free_count, free_count);
  L.setFromTriplets(lt.begin(), lt.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> lsolver(L);
  CheckInvariant(lsolver.info() == Eigen::Success, "attachment matrix is not positive definite");
  const Eigen::VectorXd b = lsolver.solve(rhs);
  for (int u = 0; u < m; ++u)
    if (free_index[u] >= 0) mid[u] = float(b[free_index[u]]);
  return mid;
}

// Step 5: one body's closed mesh. Front and back vertices per inside point, one shared vertex
// per contour crossing; marching-squares cells fan-triangulated.
void AppendClosedBodyMesh(const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing,
                          const std::vector<float>& mid, const std::vector<float>& half, const LiftFrame& frame,
                          int body_index, Mesh& mesh) {
  const int m = static_cast<int>(grid.inside_points.size());
  const int g = frame.g;
  std::vector<int> front_id(m), back_id(m);
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    const double cu = gi * g + 0.5, cv = gj * g + 0.5;
    const Eigen::Vector2f xy = frame.ToObject(cu, cv);
    front_id[u] = static_cast<int>(mesh.positions.size());
    mesh.positions.emplace_back(xy.x(), xy.y(), mid[u] + half[u]);
    mesh.uvs.emplace_back(float(cu), float(cv));
    back_id[u] = static_cast<int>(mesh.positions.size());
    mesh.positions.emplace_back(xy.x(), xy.y(), mid[u] - half[u]);
    mesh.uvs.emplace_back(float(cu), float(cv));
  }
  std::vector<std::array<int, 4>> crossing_id(m, {-1, -1, -1, -1});
  auto crossing_vertex = [&](int u, int d) {
    int& id = crossing_id[u][d];
    if (id >= 0) return id;
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    const double t = crossing[u][d] * g;
    const double cu = gi * g + 0.5 + kDx[d] * t, cv = gj * g + 0.5 + kDy[d] * t;
    const Eigen::Vector2f xy = frame.ToObject(cu, cv);
    id = static_cast<int>(mesh.positions.size());
    mesh.positions.emplace_back(xy.x(), xy.y(), mid[u]);
    mesh.uvs.emplace_back(float(cu), float(cv));
    return id;
  };
  std::vector<int> poly_front, poly_back;
  for (int cj = grid.j0; cj < grid.j0 + grid.h - 1; ++cj) {
    for (int ci = grid.i0; ci < grid.i0 + grid.w - 1; ++ci) {
      int corner_u[4];
      bool any = false;
      for (int k = 0; k < 4; ++k) {
        const int gi = ci + kCornerDx[k], gj = cj + kCornerDy[k];
        corner_u[k] = grid.Inside(gi, gj) ? grid.unknown[grid.Index(gi, gj)] : -1;
        any |= corner_u[k] >= 0;
      }
      if (!any) continue;
      poly_front.clear();
      poly_back.clear();
      for (int k = 0; k < 4; ++k) {
        const int next = (k + 1) % 4;
        if (corner_u[k] >= 0) {
          poly_front.push_back(front_id[corner_u[k]]);
          poly_back.push_back(back_id[corner_u[k]]);
        }
        if ((corner_u[k] >= 0) != (corner_u[next] >= 0)) {
          // The crossing belongs to the inside endpoint, in the direction of the outside one.
          const int c = corner_u[k] >= 0 ? crossing_vertex(corner_u[k], k) : crossing_vertex(corner_u[next], (k + 2) % 4);
          poly_front.push_back(c);
          poly_back.push_back(c);
        }
      }
      AppendFan(mesh, poly_front, poly_back, body_index);
    }
  }
}

void LiftBodiesOnTheirOwn(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                          const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                          float slab_half, LiftReport& rep, Asset3D& asset) {
  const float lift_eps = 1.0f / frame.size;  // a later body floats one pixel above the surface it sits on
  std::vector<float> front_so_far(size_t(frame.n) * frame.n, kNoSurface);
  const int n = static_cast<int>(drawing.parts.size());
  Progress progress("lift: inflate bodies", n);
  for (int i = 0; i < n; ++i) {
    progress.Tick();
    if (plan.root[i] != 0 || drawing.layers[i].roi.area() == 0) continue;
    const int label = i + 1;
    const Layer& layer = drawing.layers[i];
    const LayerSampler sample(layer);
    auto tsolve = Clock::now();
    const BodyGrid grid = GridOver(layer.roi, sample, frame.g);
    if (grid.inside_points.empty()) continue;  // thinner than the grid: nothing to inflate
    const auto crossing = ContourCrossings(grid, sample, frame.g);
    const ShapePrior shape = body_shape(i);
    rep.parts[i].shape = shape;
    const std::vector<float> half = HalfThickness(shape, grid, crossing, frame, options, cap, slab_half, false);
    std::vector<float> mid = AttachMidSurface(grid, half, shape, front_so_far, frame.n);
    for (float& v : mid) v += lift_eps;
    for (size_t u = 0; u < mid.size(); ++u) {
      const int idx = grid.inside_points[u];
      const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
      if (gi >= 0 && gj >= 0 && gi < frame.n && gj < frame.n) {
        float& f = front_so_far[size_t(gj) * frame.n + gi];
        f = std::max(f, mid[u] + half[u]);
      }
    }
    rep.seconds_solve += Since(tsolve);
    auto tmesh = Clock::now();
    const int first_face = static_cast<int>(asset.mesh.faces.size());
    AppendClosedBodyMesh(grid, crossing, mid, half, frame, static_cast<int>(asset.bodies.size()), asset.mesh);
    CheckTriangleLimit(drawing, asset.mesh, options);
    rep.parts[i].triangles = static_cast<int>(asset.mesh.faces.size()) - first_face;
    rep.parts[i].max_half_thickness = MaxOf(half);
    asset.bodies.push_back(ComposeBodyTexture(drawing, label, plan.members[label], options.back, plan.hidden_on[label]));
    rep.seconds_mesh += Since(tmesh);
  }
}

// ---------------------------------------------------------------------------------------------
// Depth model "object" (issue 16): one closed surface over the drawing's whole silhouette, whose
// half thickness is one field (the object's shape prior); each body owns the grid points where
// it is the top layer, so adjacent parts share one continuous surface and one depth range.

// The whole drawing as one layer (its alpha is the union of the layers').
Layer WholeDrawing(const Drawing& drawing) {
  Layer whole;
  whole.roi = cv::Rect(0, 0, drawing.raster.cols, drawing.raster.rows);
  whole.rgba = drawing.raster;
  return whole;
}

// The body (label, 0 = none) on top at every lift grid point (`top`), or the one painted first.
std::vector<int> BodyPerPoint(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame, bool top) {
  std::vector<int> owner(size_t(frame.n) * frame.n, 0);
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (plan.root[i] != 0) continue;
    const Layer& layer = drawing.layers[i];
    if (layer.roi.area() == 0) continue;
    const LayerSampler sample(layer);
    for (int j = std::max(0, layer.roi.y / frame.g); j <= std::min(frame.n - 1, (layer.roi.y + layer.roi.height) / frame.g); ++j)
      for (int k = std::max(0, layer.roi.x / frame.g); k <= std::min(frame.n - 1, (layer.roi.x + layer.roi.width) / frame.g); ++k) {
        int& o = owner[size_t(j) * frame.n + k];
        if ((top || o == 0) && sample(k * frame.g, j * frame.g) >= 0.5f) o = int(i) + 1;
      }
  }
  return owner;
}

// The object's grid: inside where some body is, crossings of the outline from the drawing's
// own alpha.
BodyGrid ObjectGrid(const std::vector<int>& owner, const LiftFrame& frame) {
  BodyGrid grid;
  grid.i0 = -1;
  grid.j0 = -1;
  grid.w = frame.n + 2;
  grid.h = frame.n + 2;
  grid.alpha.assign(size_t(grid.w) * grid.h, 0.f);
  grid.unknown.assign(size_t(grid.w) * grid.h, -1);
  for (int j = 0; j < frame.n; ++j)
    for (int i = 0; i < frame.n; ++i)
      if (owner[size_t(j) * frame.n + i] != 0) {
        const int idx = grid.Index(i, j);
        grid.alpha[idx] = 1.f;
        grid.unknown[idx] = static_cast<int>(grid.inside_points.size());
        grid.inside_points.push_back(idx);
      }
  return grid;
}

// Step 5, object model: the front sheet's cells split between the bodies on top at their
// corners, the back sheet's between the bodies painted first there (seen from behind, a drawing
// shows its bottom layer first, as the key-view prior of propagation assumes). A cell edge
// between two owners gets its own vertex on that sheet (the sheet runs on across it: no groove
// between parts), crossing where the later body's alpha does; an edge to the outside one vertex
// at z = 0 that both sheets share, where the drawing's own alpha crosses (the sheets meet at the
// outline). Cells split into three or more runs leave a centre polygon: the front sheet gives it
// to the latest body, the back sheet to the earliest.
class ObjectMesher {
 public:
  // `z_offset`: the mid-plane of this surface (0 for the object, +-s for a far-side twin).
  // `merge_tolerance`: how far (object units) a merged block's surface may depart from the
  // grid's (0: every cell on its own).
  ObjectMesher(const Drawing& drawing, const std::vector<int>& front_owner, const std::vector<int>& back_owner,
               const BodyGrid& grid, const std::vector<float>& half, const LiftFrame& frame, Mesh& mesh,
               float merge_tolerance, float z_offset = 0)
      : drawing_(drawing), owner_{&front_owner, &back_owner}, grid_(grid), half_(half), frame_(frame), mesh_(mesh),
        merge_tolerance_(merge_tolerance), z_offset_(z_offset), silhouette_(silhouette_layer_) {}

  // Meshes both sheets; body_index(label) gives the Asset3D body of a label.
  void Run(const std::function<int(int)>& body_index) {
    const int n = frame_.n;
    for (int sheet = 0; sheet < 2; ++sheet) {
      point_vertex_[sheet].assign(size_t(n) * n, -1);
      PlanBlocks(sheet);
      MarkCorners(sheet);
      for (int j = -1; j < n; ++j)
        for (int i = -1; i < n; ++i) {
          const int block = cell_block_[CellIndex(i, j)];
          if (block == 1) Cell(sheet, i, j, body_index);
          else if (block > 1) Block(sheet, i, j, block, body_index);
        }
    }
  }

 private:
  // Adaptive mesh (issue 20): the grid has a cell per 2 px, which a view's outline needs (the
  // inflated surface is steep there) but a smooth interior does not; per-face work was half of
  // the render with the dolphin's 130 k triangles. Square blocks of 8, 4 or 2 cells, aligned to
  // their size, become one polygon where all their points belong to one body on this sheet and
  // the surface departs from the block's centre fan by at most merge_tolerance_. Coarsest first.
  void PlanBlocks(int sheet) {
    const int n = frame_.n;
    cell_block_.assign(size_t(n + 1) * (n + 1), 1);
    if (merge_tolerance_ <= 0) return;
    for (int size : {8, 4, 2})
      for (int j = 0; j + size < n; j += size)
        for (int i = 0; i + size < n; i += size) {
          if (cell_block_[CellIndex(i, j)] != 1 || !OneOwner(sheet, i, j, size) || !Flat(i, j, size)) continue;
          for (int y = j; y < j + size; ++y)
            for (int x = i; x < i + size; ++x) cell_block_[CellIndex(x, y)] = 0;
          cell_block_[CellIndex(i, j)] = uint8_t(size);
        }
  }
  bool OneOwner(int sheet, int i, int j, int size) const {
    const int owner = Owner(sheet, i, j);
    if (owner == 0) return false;
    for (int y = j; y <= j + size; ++y)
      for (int x = i; x <= i + size; ++x)
        if (Owner(sheet, x, y) != owner) return false;
    return true;
  }
  // Whether the fan of four triangles from the block's centre point to its corners stays
  // within merge_tolerance_ of every grid point's half thickness (the sheets mirror each other,
  // so one test serves both; the neighbours' extra points along a side only bring it closer).
  bool Flat(int i, int j, int size) const {
    const int h = size / 2;
    const float centre = Half(i + h, j + h);
    const float corner[4] = {Half(i, j), Half(i + size, j), Half(i + size, j + size), Half(i, j + size)};
    for (int y = 0; y <= size; ++y)
      for (int x = 0; x <= size; ++x) {
        // Local coordinates from the centre, in half sides: the triangle is the quarter the
        // point lies in (top, right, bottom, left), spanned by its two corners.
        const float s = float(x - h) / h, t = float(y - h) / h;
        int k;  // the quarter's first corner in walk order; k + 1 is its second
        if (std::abs(t) >= std::abs(s)) k = t < 0 ? 0 : 2;
        else k = s > 0 ? 1 : 3;
        // Corner k and k + 1 at (cx, cy) and (dx, dy) in these coordinates; p = a c + b d.
        const float cx = kCornerDx[k] * 2 - 1.f, cy = kCornerDy[k] * 2 - 1.f;
        const float dx = kCornerDx[(k + 1) % 4] * 2 - 1.f, dy = kCornerDy[(k + 1) % 4] * 2 - 1.f;
        const float det = cx * dy - cy * dx;
        const float a = (s * dy - t * dx) / det, b = (cx * t - cy * s) / det;
        const float fan = centre + a * (corner[k] - centre) + b * (corner[(k + 1) % 4] - centre);
        if (std::abs(fan - Half(i + x, j + y)) > merge_tolerance_) return false;
      }
    return true;
  }
  // Every grid point that is a corner of a cell or block of this sheet: a block's side keeps
  // them, so it meets smaller neighbours edge to edge (no T-junction, no crack).
  void MarkCorners(int sheet) {
    const int n = frame_.n;
    corner_.assign(size_t(n) * n, 0);
    const auto mark = [&](int i, int j) {
      if (i >= 0 && j >= 0 && i < n && j < n) corner_[size_t(j) * n + i] = 1;
    };
    for (int j = -1; j < n; ++j)
      for (int i = -1; i < n; ++i) {
        const int block = cell_block_[CellIndex(i, j)];
        if (block == 0) continue;
        bool any = false;
        for (int k = 0; k < 4; ++k) any |= Owner(sheet, i + kCornerDx[k] * block, j + kCornerDy[k] * block) != 0;
        if (any)
          for (int k = 0; k < 4; ++k) mark(i + kCornerDx[k] * block, j + kCornerDy[k] * block);
      }
  }
  // A merged block: its centre point fanned to the marked points around its sides, walked in
  // the cells' order (right, down, left, up).
  void Block(int sheet, int i, int j, int size, const std::function<int(int)>& body_index) {
    std::vector<int> polygon{PointVertex(sheet, i + size / 2, j + size / 2)};
    for (int k = 0; k < 4; ++k) {
      const int x0 = i + kCornerDx[k] * size, y0 = j + kCornerDy[k] * size;
      for (int step = 0; step < size; ++step) {
        const int x = x0 + kDx[k] * step, y = y0 + kDy[k] * step;
        if (corner_[size_t(y) * frame_.n + x]) polygon.push_back(PointVertex(sheet, x, y));
      }
    }
    polygon.push_back(polygon[1]);
    AppendSheet(mesh_, polygon, sheet, body_index(Owner(sheet, i, j)));
  }
  size_t CellIndex(int i, int j) const { return size_t(j + 1) * (frame_.n + 1) + (i + 1); }

  int Owner(int sheet, int i, int j) const {
    return i >= 0 && j >= 0 && i < frame_.n && j < frame_.n ? (*owner_[sheet])[size_t(j) * frame_.n + i] : 0;
  }
  float Half(int i, int j) const { return half_[grid_.unknown[grid_.Index(i, j)]]; }
  const LayerSampler& Sampler(int label) {
    auto it = samplers_.find(label);
    if (it == samplers_.end()) it = samplers_.emplace(label, LayerSampler(drawing_.layers[label - 1])).first;
    return it->second;
  }
  int AddVertex(double u, double v, float z) {
    const Eigen::Vector2f xy = frame_.ToObject(u, v);
    mesh_.positions.emplace_back(xy.x(), xy.y(), z + z_offset_);
    mesh_.uvs.emplace_back(float(u), float(v));
    return static_cast<int>(mesh_.positions.size()) - 1;
  }
  int PointVertex(int sheet, int i, int j) {
    int& id = point_vertex_[sheet][size_t(j) * frame_.n + i];
    if (id < 0) id = AddVertex(i * frame_.g + 0.5, j * frame_.g + 0.5, sheet ? -Half(i, j) : Half(i, j));
    return id;
  }
  // The vertex of `sheet` on the edge from point (i, j) in direction d (the owners differ).
  int EdgeVertex(int sheet, int i, int j, int d) {
    const int i2 = i + kDx[d], j2 = j + kDy[d];
    const int a = Owner(sheet, i, j), b = Owner(sheet, i2, j2);
    const bool outline = a == 0 || b == 0;
    // Key: the edge's left/top endpoint, its orientation and (inside the outline) the sheet.
    const int ki = std::min(i, i2), kj = std::min(j, j2);
    const int64_t key = (((int64_t(kj) + 1) * (frame_.n + 2) + (ki + 1)) * 2 + (d % 2)) * 3 + (outline ? 2 : sheet);
    auto it = edges_.find(key);
    if (it != edges_.end()) return it->second;
    // Measure from the inside endpoint against the outside (the drawing's alpha), else from the
    // later painted body.
    const bool from_first = outline ? a != 0 : a > b;
    const int fi = from_first ? i : i2, fj = from_first ? j : j2, fd = from_first ? d : (d + 2) % 4;
    const LayerSampler& sample = outline ? silhouette_ : Sampler(std::max(a, b));
    const float t = EdgeCrossing(sample, fi * frame_.g, fj * frame_.g, fd, frame_.g);
    const double u = fi * frame_.g + 0.5 + kDx[fd] * t * frame_.g, v = fj * frame_.g + 0.5 + kDy[fd] * t * frame_.g;
    float z = 0;
    if (!outline) {
      const float h = (1 - t) * Half(fi, fj) + t * Half(fi + kDx[fd], fj + kDy[fd]);
      z = sheet ? -h : h;
    }
    const int id = AddVertex(u, v, z);
    edges_.emplace(key, id);
    return id;
  }

  void Cell(int sheet, int ci, int cj, const std::function<int(int)>& body_index) {
    int owner[4];
    bool any = false, same = true;
    for (int k = 0; k < 4; ++k) {
      owner[k] = Owner(sheet, ci + kCornerDx[k], cj + kCornerDy[k]);
      any |= owner[k] != 0;
      same &= owner[k] == owner[0];
    }
    if (!any) return;
    auto corner = [&](int k) { return PointVertex(sheet, ci + kCornerDx[k], cj + kCornerDy[k]); };
    // The crossing on the cell edge from corner k to corner k + 1 (walk direction k).
    auto edge = [&](int k) { return EdgeVertex(sheet, ci + kCornerDx[k], cj + kCornerDy[k], k); };
    std::vector<int> polygon;
    if (same) {
      for (int k = 0; k < 4; ++k) polygon.push_back(corner(k));
      AppendSheet(mesh_, polygon, sheet, body_index(owner[0]));
      return;
    }
    int start = 0;  // a corner where a run begins
    while (owner[start] == owner[(start + 3) % 4]) ++start;
    std::vector<int> centre;
    int runs = 0, winner = 0;
    for (int k = start, done = 0; done < 4;) {
      const int label = owner[k];
      polygon.assign(1, edge((k + 3) % 4));  // the edge entering the run
      while (done < 4 && owner[k] == label) {
        if (label != 0) polygon.push_back(corner(k));  // outside corners have no vertices
        k = (k + 1) % 4;
        ++done;
      }
      polygon.push_back(edge((k + 3) % 4));  // the edge leaving the run
      centre.push_back(polygon.back());
      ++runs;
      if (label != 0) {
        winner = winner == 0 ? label : (sheet == 0 ? std::max(winner, label) : std::min(winner, label));
        AppendSheet(mesh_, polygon, sheet, body_index(label));
      }
    }
    if (runs >= 3 && winner != 0) AppendSheet(mesh_, centre, sheet, body_index(winner));
  }

  const Drawing& drawing_;
  const std::vector<int>* owner_[2];  // front, back
  const BodyGrid& grid_;
  const std::vector<float>& half_;
  const LiftFrame& frame_;
  Mesh& mesh_;
  float merge_tolerance_ = 0;
  float z_offset_ = 0;
  std::vector<uint8_t> cell_block_;  // per cell (from -1): its block's side at its top-left cell, 1 alone, 0 inside
  std::vector<uint8_t> corner_;      // per grid point: a corner of some cell or block (MarkCorners)
  Layer silhouette_layer_ = WholeDrawing(drawing_);
  LayerSampler silhouette_;
  std::vector<int> point_vertex_[2];
  std::map<int64_t, int> edges_;
  std::map<int, LayerSampler> samplers_;
};

// Far-side completion (issue 16; Monster Mash duplicates the parts a profile draws once): in a
// profile, thin limbs that hang below the body or stand on it (legs, ears, antlers) exist on
// both sides of the body's mid-plane. Limbs are what an opening of the silhouette by a disk of
// 0.3 x the body's largest inscribed radius takes away, when longer (vertically) than twice
// their mean width and touching the rest at their top or bottom end; each is twinned at
// +-0.6 x the body's half thickness where it attaches (TwinnedLimbs).
struct Limb {
  std::vector<int> owner;  // the limb's points with their owners, 0 elsewhere (lift grid)
  float offset = 0;        // object units from the mid-plane
  bool stands = false;     // attached at its top and reaching the silhouette's bottom (a leg)
  bool carries = false;    // stands, and the rest of the silhouette ends above its middle (a trunk)
};

std::vector<Limb> FindLimbs(const std::vector<int>& owner, const BodyGrid& grid, const std::vector<float>& half,
                            const LiftFrame& frame) {
  const int n = frame.n;
  cv::Mat mask(n, n, CV_8U);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) mask.at<uint8_t>(j, i) = owner[size_t(j) * n + i] ? 255 : 0;
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double radius = 0;
  cv::minMaxLoc(distance, nullptr, &radius);
  const int open_r = std::max(2, int(std::lround(0.3 * radius)));
  cv::Mat body, thin, labels, stats, centroids;
  cv::morphologyEx(mask, body, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * open_r + 1, 2 * open_r + 1}));
  const cv::Rect box = cv::boundingRect(mask);
  int body_bottom = -1;
  for (int j = 0; j < n; ++j)
    if (cv::countNonZero(body.row(j))) body_bottom = j;
  thin = mask & ~body;
  const int count = cv::connectedComponentsWithStats(thin, labels, stats, centroids, 8, CV_32S);
  cv::Mat near_body;
  cv::dilate(body, near_body, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  std::vector<Limb> limbs;
  for (int c = 1; c < count; ++c) {
    const int h = stats.at<int>(c, cv::CC_STAT_HEIGHT), area = stats.at<int>(c, cv::CC_STAT_AREA);
    const int top = stats.at<int>(c, cv::CC_STAT_TOP), left = stats.at<int>(c, cv::CC_STAT_LEFT);
    const int right = left + stats.at<int>(c, cv::CC_STAT_WIDTH);
    if (h < 0.12 * box.height || h < 2.0 * double(area) / h) continue;  // short or not elongated
    // Where it touches the body: at its top (a leg) or its bottom (an ear), not along its side;
    // the body's cross-section there is its deepest point in the contact columns.
    double contact_y = 0, contact_half = 0;
    int contacts = 0;
    std::set<int> columns;
    for (int j = top; j < top + h; ++j)
      for (int i = left; i < right; ++i)
        if (labels.at<int>(j, i) == c && near_body.at<uint8_t>(j, i)) {
          ++contacts;
          contact_y += j;
          columns.insert(i);
        }
    for (int i : columns)
      for (int j = 0; j < n; ++j)
        if (body.at<uint8_t>(j, i)) contact_half = std::max(contact_half, double(half[grid.unknown[grid.Index(i, j)]]));
    if (contacts == 0) continue;  // a separate piece, not a limb
    const double where = (contact_y / contacts - top) / std::max(1, h - 1);
    if (where > 0.25 && where < 0.75) continue;
    Limb limb;
    limb.owner.assign(size_t(n) * n, 0);
    for (int j = top; j < top + h; ++j)
      for (int i = left; i < right; ++i)
        if (labels.at<int>(j, i) == c) limb.owner[size_t(j) * n + i] = owner[size_t(j) * n + i];
    limb.offset = float(0.6 * contact_half);
    limb.stands = where <= 0.25 && top + h >= box.y + box.height - std::max(2.0, 0.05 * box.height);
    limb.carries = limb.stands && body_bottom < top + h / 2;
    limbs.push_back(std::move(limb));
  }
  return limbs;
}

// The one limb standing under the whole rest of the silhouette, if it is the only one that
// stands: a palm's trunk, a lamp's stem, a mushroom's stalk.
const Limb* FindStalk(const std::vector<Limb>& limbs) {
  if (std::count_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }) != 1) return nullptr;
  const auto it = std::find_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; });
  return it->carries ? &*it : nullptr;
}

// The limbs twinned on the far side. Limbs that stand on the ground are twinned only when the
// profile shows at least two (a deer's fore and hind legs, a table's two legs): a single one
// (a stalk, or a post beside a house) stands on the mid-plane.
std::vector<Limb> TwinnedLimbs(std::vector<Limb> limbs) {
  if (std::count_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }) < 2)
    limbs.erase(std::remove_if(limbs.begin(), limbs.end(), [](const Limb& l) { return l.stands; }), limbs.end());
  return limbs;
}

// A part given its own shape (--part-shape) follows that shape over its own mask where it is the
// top layer; the surface stays continuous (edges interpolate between the two sides).
void ApplyPartShapes(const Drawing& drawing, const BodyPlan& plan, const std::vector<int>& owner, const BodyGrid& grid,
                     const LiftFrame& frame, const InflateOptions& options,
                     const std::function<ShapePrior(int)>& body_shape, float cap, float slab_half, LiftReport& rep,
                     std::vector<float>& half) {
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (plan.root[i] != 0) continue;
    rep.parts[i].shape = body_shape(int(i));
    if (rep.parts[i].shape == rep.shape) continue;
    const LayerSampler sample(drawing.layers[i]);
    const BodyGrid own = GridOver(drawing.layers[i].roi, sample, frame.g);
    if (own.inside_points.empty()) continue;
    const std::vector<float> own_half =
        HalfThickness(rep.parts[i].shape, own, ContourCrossings(own, sample, frame.g), frame, options, cap, slab_half, false);
    for (size_t u = 0; u < own.inside_points.size(); ++u) {
      const int idx = own.inside_points[u];
      const int gi = own.i0 + idx % own.w, gj = own.j0 + idx / own.w;
      if (gi >= 0 && gj >= 0 && gi < frame.n && gj < frame.n && owner[size_t(gj) * frame.n + gi] == int(i) + 1)
        half[grid.unknown[grid.Index(gi, gj)]] = own_half[u];
    }
  }
}

// The object's surface before meshing: who owns each grid point (front and back sheet), the
// grid, the outline's crossings (from the drawing's own alpha, the union of the layers) and the
// half thickness of every inside point.
struct ObjectField {
  std::vector<int> owner, back_owner;
  BodyGrid grid;
  std::vector<std::array<float, 4>> crossing;
  std::vector<float> half;
};

// The side silhouette's area over the drawing's, of a surface symmetric about the mid-plane: each
// grid row is as wide, seen from the side, as twice its largest half thickness.
double SideOverFrontArea(const BodyGrid& grid, const LiftFrame& frame, const std::vector<float>& half) {
  std::vector<float> row_max(grid.h, 0.f);
  for (size_t u = 0; u < grid.inside_points.size(); ++u) {
    float& m = row_max[grid.inside_points[u] / grid.w];
    m = std::max(m, half[u]);
  }
  double side = 0;
  for (float m : row_max) side += 2 * m / frame.spacing;
  return grid.inside_points.empty() ? 0 : side / double(grid.inside_points.size());
}

// InflateOptions::max_side_area: the surface scaled in depth so that, turned a quarter, it
// covers at most that share of the drawing's area.
void CapSideArea(const BodyGrid& grid, const LiftFrame& frame, double max_side_area, LiftReport& rep,
                 std::vector<float>& half) {
  rep.side_over_front_area = SideOverFrontArea(grid, frame, half);
  rep.side_area_scale = 1;
  if (max_side_area <= 0 || rep.side_over_front_area <= max_side_area) return;
  rep.side_area_scale = max_side_area / rep.side_over_front_area;
  for (float& h : half) h *= float(rep.side_area_scale);
}

// Step 3 of the object model: the half thickness under the drawing's prior, parts given their
// own shape (--part-shape) following theirs.
void SolveObjectHalfThickness(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                              const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                              float slab_half, LiftReport& rep, ObjectField& field) {
  field.half = HalfThickness(rep.shape, field.grid, field.crossing, frame, options, cap, slab_half, true,
                             IsProfile(rep.cues) ? kThinPartRadius : kFrontThinPartRadius);
  ApplyPartShapes(drawing, plan, field.owner, field.grid, frame, options, body_shape, cap, slab_half, rep, field.half);
  if (rep.shape == ShapePrior::kRound) CapSideArea(field.grid, frame, options.max_side_area, rep, field.half);
}

// Step 4 (profiles): the limbs to twin on the far side. A profile standing on one stalk under
// the whole rest (FindStalk) is re-solved as revolved first when the prior was chosen
// automatically: a tree's crown, a lampshade or a mushroom's cap is round about its stalk, so
// seen from the side it is about as wide as from the front, which inflation of the profile
// (a thin crown) is not. On gt3d's two trees: palm 0.421 -> 0.525, common tree 0.687 -> 0.712
// (mean silhouette IoU over views 1-50).
std::vector<Limb> PlanFarSide(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                              const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                              float slab_half, LiftReport& rep, ObjectField& field) {
  if (!options.far_side_twins || !IsProfile(rep.cues)) return {};
  std::vector<Limb> limbs = FindLimbs(field.owner, field.grid, field.half, frame);
  if (options.shape == ShapePrior::kAuto && FindStalk(limbs) && rep.shape != ShapePrior::kRevolve) {
    rep.shape = ShapePrior::kRevolve;
    rep.shape_reason = "a profile standing on one stalk under the whole rest (a tree, a lamp, a mushroom): revolved";
    SolveObjectHalfThickness(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
    limbs = FindLimbs(field.owner, field.grid, field.half, frame);
  }
  return TwinnedLimbs(std::move(limbs));
}

// Step 5 of the object model: the surface, less the twinned limbs, then each limb as a tube on
// both sides of the mid-plane. `body_index` numbers bodies in the order the cells meet them.
void MeshObject(const Drawing& drawing, const LiftFrame& frame, const ObjectField& field,
                const std::vector<Limb>& limbs, float merge_tolerance, const std::function<int(int)>& body_index,
                Mesh& mesh) {
  std::vector<int> main_front = field.owner, main_back = field.back_owner;
  for (const Limb& limb : limbs)
    for (size_t k = 0; k < main_front.size(); ++k)
      if (limb.owner[k]) main_front[k] = main_back[k] = 0;
  ObjectMesher(drawing, main_front, main_back, field.grid, field.half, frame, mesh, merge_tolerance).Run(body_index);
  for (const Limb& limb : limbs) {
    const BodyGrid limb_grid = ObjectGrid(limb.owner, frame);
    const std::vector<float> limb_half = RoundHalfThickness(limb_grid, frame.spacing);  // a tube
    for (float side : {1.f, -1.f})
      ObjectMesher(drawing, limb.owner, limb.owner, limb_grid, limb_half, frame, mesh, merge_tolerance, side * limb.offset)
          .Run(body_index);
  }
}

// Steps 3-6 of the object model: the owners, the object's half thickness, the surface (limbs
// twinned on the far side in profiles), the textures.
void LiftObjectSurface(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                       const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                       float slab_half, LiftReport& rep, Asset3D& asset) {
  auto tsolve = Clock::now();
  ObjectField field;
  field.owner = BodyPerPoint(drawing, plan, frame, true);
  field.back_owner = BodyPerPoint(drawing, plan, frame, false);
  field.grid = ObjectGrid(field.owner, frame);
  if (field.grid.inside_points.empty()) return;
  field.crossing = ContourCrossings(field.grid, LayerSampler(WholeDrawing(drawing)), frame.g);
  SolveObjectHalfThickness(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
  const std::vector<Limb> limbs = PlanFarSide(drawing, plan, frame, options, body_shape, cap, slab_half, rep, field);
  for (int u = 0; u < int(field.grid.inside_points.size()); ++u) {
    const int idx = field.grid.inside_points[u];
    const int label = field.owner[size_t(idx / field.grid.w - 1) * frame.n + (idx % field.grid.w - 1)];
    rep.parts[label - 1].max_half_thickness = std::max(rep.parts[label - 1].max_half_thickness, field.half[u]);
  }
  rep.seconds_solve += Since(tsolve);

  auto tmesh = Clock::now();
  // The bodies' textures depend on neither the mesh nor one another: every planned body's is
  // composed in parallel while the surface is meshed (which runs on one thread); the mesh then
  // says which bodies it has and in what order.
  const auto compose = [&](int label) {
    return ComposeBodyTexture(drawing, label, plan.members.at(label), options.back, plan.hidden_on.at(label));
  };
  std::vector<std::optional<BodyTexture>> textures(drawing.parts.size() + 1);  // by label
  tbb::task_group composing;
  composing.run([&] {
    tbb::parallel_for(size_t(1), textures.size(), [&](size_t label) {
      if (plan.root[label - 1] == 0) textures[label] = compose(int(label));
    });
  });
  std::map<int, int> body_of_label;
  auto body_index = [&](int label) { return body_of_label.emplace(label, int(body_of_label.size())).first->second; };
  MeshObject(drawing, frame, field, limbs, float(options.merge_tolerance_px / frame.size), body_index, asset.mesh);
  rep.far_side_twins = static_cast<int>(limbs.size());
  CheckTriangleLimit(drawing, asset.mesh, options);  // throws after cancelling and waiting for the textures
  composing.wait();
  std::vector<int> label_of_body(body_of_label.size());
  for (const auto& [label, index] : body_of_label) label_of_body[index] = label;
  asset.bodies.resize(label_of_body.size());
  for (size_t b = 0; b < label_of_body.size(); ++b) {
    std::optional<BodyTexture>& texture = textures.at(size_t(label_of_body[b]));
    asset.bodies[b] = texture ? std::move(*texture) : compose(label_of_body[b]);
  }
  for (size_t f = 0; f < asset.mesh.faces.size(); ++f) rep.parts[label_of_body[asset.mesh.face_body[f]] - 1].triangles++;
  rep.seconds_mesh += Since(tmesh);
}

// The drawing's prior (auto: from its cues) and each body's.
std::function<ShapePrior(int)> ResolveShapes(const Drawing& drawing, const BodyPlan& plan, const InflateOptions& options,
                                             const cv::Rect& bbox, LiftReport& rep) {
  rep.cues = MeasureShapeCues(drawing, plan.root);
  if (options.shape == ShapePrior::kAuto) {
    rep.shape = options.depth_model == DepthModel::kObject ? ChooseObjectShape(rep.cues, &rep.shape_reason)
                                                           : ChooseShape(rep.cues, &rep.shape_reason);
  } else {
    rep.shape = options.shape;
    rep.shape_reason = "--shape " + ToString(options.shape);
  }
  for (const auto& part_shape : options.part_shapes) {
    const std::string& id = part_shape.first;
    if (std::none_of(drawing.parts.begin(), drawing.parts.end(), [&](const Part& p) { return p.id == id; }))
      throw InputError("--part-shape: " + drawing.doc.source + " has no part with id '" + id + "'");
  }
  spdlog::info("lift: {} depth, shape {} ({}); cues {}", ToString(options.depth_model), ToString(rep.shape),
               rep.shape_reason, rep.cues.ToJson().dump());
  const double axis_px = bbox.x + bbox.width / 2.0;
  const bool per_part_auto = options.depth_model == DepthModel::kParts;
  return [&drawing, &options, &rep, axis_px, per_part_auto](int i) {
    for (const auto& [id, shape] : options.part_shapes)
      if (id == drawing.parts[i].id) return shape;
    // A revolved drawing revolves the bodies symmetric about its axis; the others (a teapot's
    // spout and handle) keep inflation.
    if (per_part_auto && rep.shape == ShapePrior::kRevolve && options.shape == ShapePrior::kAuto &&
        MirrorIou(LayerMaskOnRaster(drawing.layers[i], drawing.raster.size()), axis_px) < 0.8)
      return ShapePrior::kInflate;
    return rep.shape;
  };
}

}  // namespace

Asset3D InflateDrawing(const Drawing& drawing, const InflateOptions& options, LiftReport* report) {
  options.Check();
  LiftFrame frame;
  frame.size = drawing.size();
  frame.g = options.grid_px > 0 ? options.grid_px : std::max(1, (int)std::lround(frame.size / 256.0));
  frame.n = (frame.size + frame.g - 1) / frame.g;
  frame.spacing = double(frame.g) / frame.size;

  Asset3D asset;
  asset.size = frame.size;
  asset.view_size = frame.size;
  asset.scale = frame.size;
  cv::Mat alpha;
  cv::extractChannel(drawing.raster, alpha, 3);
  const cv::Rect bbox = cv::boundingRect(alpha);
  asset.input_center = {bbox.x + bbox.width / 2.0, bbox.y + bbox.height / 2.0};
  asset.center = asset.input_center;
  frame.input_center = asset.input_center;
  const double longest = double(std::max(bbox.width, bbox.height)) / frame.size;
  const float cap = static_cast<float>(options.max_half_thickness * longest);

  LiftReport local_report;
  LiftReport& rep = report ? *report : local_report;
  rep = LiftReport{};
  rep.depth_model = options.depth_model;

  auto t0 = Clock::now();
  const BodyPlan plan = PlanBodies(drawing, options.decal_inside, rep);  // step 2
  rep.seconds_layers = Since(t0);
  const std::function<ShapePrior(int)> body_shape = ResolveShapes(drawing, plan, options, bbox, rep);
  if (options.depth_model == DepthModel::kObject) {
    // A box seen from the front is as deep as a fraction of the geometric mean of its width and
    // height, one seen side-on (a vehicle) as a multiple of its height (issue 16's measurements).
    InflateOptions object_options = options;
    double box_depth = options.box_depth * std::sqrt(double(bbox.width) * bbox.height);
    if (IsProfile(rep.cues)) {
      box_depth = options.profile_box_depth * bbox.height;
      object_options.box_bevel = options.profile_box_bevel;
    }
    const float box_half = static_cast<float>(0.5 * box_depth / frame.size);
    LiftObjectSurface(drawing, plan, frame, object_options, body_shape, cap, box_half, rep, asset);
  } else {
    const float slab_half = static_cast<float>(0.5 * options.thickness * longest);
    LiftBodiesOnTheirOwn(drawing, plan, frame, options, body_shape, cap, slab_half, rep, asset);
  }
  for (const Eigen::Vector3f& p : asset.mesh.positions) asset.bounding_radius = std::max<double>(asset.bounding_radius, p.norm());
  spdlog::info("lift: {} bodies, {} triangles, bounding radius {:.3f}", asset.bodies.size(), asset.mesh.faces.size(),
               asset.bounding_radius);
  return asset;
}

}  // namespace svg360
