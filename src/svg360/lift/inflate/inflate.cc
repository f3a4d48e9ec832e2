#include "svg360/lift/inflate/inflate.h"

#include <spdlog/spdlog.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <algorithm>
#include <array>
#include <opencv2/imgproc.hpp>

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
// deep. Row ends come from the sub-pixel contour crossings.
std::vector<float> RevolvedHalfThickness(const BodyGrid& grid, const std::vector<std::array<float, 4>>& crossing, int g,
                                         int size) {
  const int m = static_cast<int>(grid.inside_points.size());
  std::map<int, std::pair<double, double>> extent;  // grid row -> (left, right) in pixels
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    const double x = gi * g + 0.5;
    auto [it, fresh] = extent.emplace(gj, std::make_pair(1e300, -1e300));
    it->second.first = std::min(it->second.first, x - (grid.Inside(gi - 1, gj) ? 0.0 : crossing[u][2] * g));
    it->second.second = std::max(it->second.second, x + (grid.Inside(gi + 1, gj) ? 0.0 : crossing[u][0] * g));
  }
  std::vector<float> half(m);
  for (int u = 0; u < m; ++u) {
    const int idx = grid.inside_points[u];
    const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
    const auto [left, right] = extent[gj];
    const double centre = 0.5 * (left + right), radius = 0.5 * (right - left), x = gi * g + 0.5 - centre;
    half[u] = float(std::sqrt(std::max(0.0, radius * radius - x * x)) / size);
  }
  return half;
}

// Step 3, extrude: a slab of half thickness `slab_half`, rising to it over a bevel of
// `bevel` x thickness from the contour (smoothstep), or at once with bevel 0.
std::vector<float> ExtrudedHalfThickness(const BodyGrid& grid, double spacing, float slab_half, double bevel) {
  cv::Mat inside(grid.h, grid.w, CV_8U, cv::Scalar(0));
  for (int idx : grid.inside_points) inside.at<uint8_t>(idx / grid.w, idx % grid.w) = 255;
  cv::Mat distance;  // grid cells to the nearest outside point
  cv::distanceTransform(inside, distance, cv::DIST_L2, cv::DIST_MASK_5);
  const double width = bevel * 2.0 * slab_half;
  std::vector<float> half(grid.inside_points.size());
  for (size_t u = 0; u < half.size(); ++u) {
    const int idx = grid.inside_points[u];
    const double d = std::max(0.0, (distance.at<float>(idx / grid.w, idx % grid.w) - 0.5) * spacing);
    const double t = width > 0 ? std::min(1.0, d / width) : 1.0;
    half[u] = float(slab_half * (width > 0 ? t * t * (3 - 2 * t) : 1.0));
  }
  return half;
}

}  // namespace

BackMode ParseBackMode(const std::string& text) {
  if (text == "mirror") return BackMode::kMirror;
  if (text == "base") return BackMode::kBase;
  throw InputError("--back: expected 'mirror' or 'base', got '" + text + "'");
}
std::string ToString(BackMode mode) { return mode == BackMode::kMirror ? "mirror" : "base"; }

void InflateOptions::Check() const {
  CheckOption(depth > 0 && depth <= 10, "--depth", "must be in (0, 10]");
  CheckOption(max_half_thickness > 0 && max_half_thickness <= 1, "--max-thickness", "must be in (0, 1]");
  CheckOption(decal_inside > 0.5 && decal_inside <= 1, "--decal-inside", "must be in (0.5, 1]");
  CheckOption(grid_px >= 0 && grid_px <= 16, "--grid-px", "must be 0 (auto) to 16");
  CheckOption(max_triangles > 0, "--max-triangles", "must be positive");
  CheckOption(thickness > 0 && thickness <= 1, "--thickness", "must be in (0, 1]");
  CheckOption(bevel >= 0 && bevel <= 1, "--bevel", "must be in [0, 1]");
  for (const auto& [id, shape] : part_shapes)
    CheckOption(shape != ShapePrior::kAuto, "--part-shape", "a part takes inflate, revolve or extrude, not auto (" + id + ")");
}

nlohmann::json InflateOptions::ToJson() const {
  return {{"depth", depth},
          {"max_half_thickness", max_half_thickness},
          {"decal_inside", decal_inside},
          {"grid_px", grid_px},
          {"back", ToString(back)},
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
  return {{"shape", ToString(shape)},
          {"shape_reason", shape_reason},
          {"cues", cues.ToJson()},
          {"parts", parts_json},
          {"seconds", {{"layers", seconds_layers}, {"solve", seconds_solve}, {"mesh", seconds_mesh}}}};
}

Asset3D InflateDrawing(const Drawing& drawing, const InflateOptions& options, LiftReport* report) {
  options.Check();
  const int size = drawing.size();
  const int g = options.grid_px > 0 ? options.grid_px : std::max(1, (int)std::lround(size / 256.0));
  const int grid_n = (size + g - 1) / g;
  const double spacing = double(g) / size;  // grid spacing in object units

  Asset3D asset;
  asset.size = size;
  asset.scale = size;
  cv::Mat alpha;
  cv::extractChannel(drawing.raster, alpha, 3);
  const cv::Rect bbox = cv::boundingRect(alpha);
  asset.input_center = {bbox.x + bbox.width / 2.0, bbox.y + bbox.height / 2.0};
  asset.center = asset.input_center;
  const float cap = static_cast<float>(options.max_half_thickness * std::max(bbox.width, bbox.height) / size);
  const float lift_eps = 1.0f / size;  // a later body floats one pixel above the surface it sits on

  LiftReport local_report;
  LiftReport& rep = report ? *report : local_report;
  rep.parts.clear();

  auto t0 = Clock::now();
  const std::vector<int> root = ClassifyDecals(drawing, options.decal_inside);
  const int n = static_cast<int>(drawing.parts.size());
  std::vector<std::vector<int>> members(n + 1);
  for (int i = 0; i < n; ++i) {
    const int label = i + 1;
    members[root[i] == 0 ? label : root[i]].push_back(label);
    LiftReport::Entry e;
    e.label = label;
    e.role = root[i] == 0 ? "body" : "decal";
    e.parent = root[i];
    rep.parts.push_back(e);
  }
  // A decal painted over a body that lies between it and its root in paint order (a mouth line
  // on the muzzle in front of the head it is painted on) is painted on that body too, or the
  // body would hide it in the front view.
  // On its root it is left out where such a body covers it (turning would show it twice).
  std::vector<std::map<int, cv::Mat>> hidden_on(n + 1);  // per root: decal label -> mask in its roi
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
        members[b + 1].push_back(d + 1);
        covered |= here;
      }
    }
    if (cv::countNonZero(covered) > 0) hidden_on[root[d]][d + 1] = covered;
  }
  for (std::vector<int>& m : members) std::sort(m.begin(), m.end());  // paint order
  rep.seconds_layers = Since(t0);

  // Shape priors: the drawing's (auto: from its cues, issue 10), then per body.
  rep.cues = MeasureShapeCues(drawing, root);
  if (options.shape == ShapePrior::kAuto) {
    rep.shape = ChooseShape(rep.cues, &rep.shape_reason);
  } else {
    rep.shape = options.shape;
    rep.shape_reason = "--shape " + ToString(options.shape);
  }
  for (const auto& part_shape : options.part_shapes) {
    const std::string& id = part_shape.first;
    if (std::none_of(drawing.parts.begin(), drawing.parts.end(), [&](const Part& p) { return p.id == id; }))
      throw InputError("--part-shape: " + drawing.doc.source + " has no part with id '" + id + "'");
  }
  const double axis_px = bbox.x + bbox.width / 2.0;
  auto body_shape = [&](int i) {
    for (const auto& [id, shape] : options.part_shapes)
      if (id == drawing.parts[i].id) return shape;
    // A revolved drawing revolves the bodies symmetric about its axis; the others (a teapot's
    // spout and handle) keep inflation.
    if (rep.shape == ShapePrior::kRevolve && options.shape == ShapePrior::kAuto &&
        MirrorIou(LayerMaskOnRaster(drawing.layers[i], drawing.raster.size()), axis_px) < 0.8)
      return ShapePrior::kInflate;
    return rep.shape;
  };
  spdlog::info("lift: shape {} ({}); cues {}", ToString(rep.shape), rep.shape_reason, rep.cues.ToJson().dump());
  const float slab_half = static_cast<float>(0.5 * options.thickness * std::max(bbox.width, bbox.height) / size);

  // The front surface of everything placed so far, on the global grid.
  std::vector<float> front_so_far(size_t(grid_n) * grid_n, kNoSurface);
  Mesh& mesh = asset.mesh;
  auto to_object = [&](double u, double v) {
    return Eigen::Vector2f(float((u - asset.input_center.x()) / size), float((asset.input_center.y() - v) / size));
  };

  Progress progress("lift: inflate bodies", n);
  for (int i = 0; i < n; ++i) {
    progress.Tick();
    if (root[i] != 0) continue;
    const int label = i + 1;
    const Layer& layer = drawing.layers[i];
    if (layer.roi.area() == 0) continue;
    const LayerSampler sample(layer);

    // --- Grid over the body (step 1: its full mask).
    auto tsolve = Clock::now();
    BodyGrid grid;
    grid.i0 = layer.roi.x / g - 1;
    grid.j0 = layer.roi.y / g - 1;
    grid.w = (layer.roi.x + layer.roi.width) / g + 2 - grid.i0;
    grid.h = (layer.roi.y + layer.roi.height) / g + 2 - grid.j0;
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
    const int m = static_cast<int>(grid.inside_points.size());
    if (m == 0) continue;  // thinner than the grid: nothing to inflate

    // Crossing fraction per inside point and direction (1 where the neighbour is inside).
    std::vector<std::array<float, 4>> crossing(m);
    for (int u = 0; u < m; ++u) {
      const int idx = grid.inside_points[u];
      const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
      for (int d = 0; d < 4; ++d) {
        crossing[u][d] = grid.Inside(gi + kDx[d], gj + kDy[d]) ? 1.f : EdgeCrossing(sample, gi * g, gj * g, d, g);
      }
    }

    const ShapePrior shape = body_shape(i);
    rep.parts[i].shape = shape;
    std::vector<float> half(m);
    if (shape == ShapePrior::kInflate) {
      half = InflatedHalfThickness(grid, crossing, spacing, options.depth, cap);
    } else if (shape == ShapePrior::kRevolve) {
      half = RevolvedHalfThickness(grid, crossing, g, size);
    } else {
      half = ExtrudedHalfThickness(grid, spacing, slab_half, options.bevel);
    }
    float max_half = 0;
    for (float v : half) max_half = std::max(max_half, v);

    // --- Step 4: mid-surface attached to the front of earlier bodies where they overlap
    // (Dirichlet), harmonic elsewhere (Neumann at the contour); 0 when nothing is beneath.
    std::vector<float> mid(m, 0.f);
    std::vector<int> free_index(m, -1);
    int constrained = 0, free_count = 0;
    for (int u = 0; u < m; ++u) {
      const int idx = grid.inside_points[u];
      const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
      const bool on_grid = gi >= 0 && gj >= 0 && gi < grid_n && gj < grid_n;
      const float beneath = on_grid ? front_so_far[size_t(gj) * grid_n + gi] : kNoSurface;
      if (shape == ShapePrior::kRevolve) {
        // Coaxial with the drawing's axis (z = 0), pushed forward only where the drawing puts
        // it in front of an earlier body, so the front view still shows it on top.
        mid[u] = beneath == kNoSurface ? 0.f : std::max(0.f, beneath - half[u]);
      } else if (beneath != kNoSurface) {
        mid[u] = beneath;
        ++constrained;
      } else {
        free_index[u] = free_count++;
      }
    }
    if (shape != ShapePrior::kRevolve && constrained > 0 && free_count > 0) {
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
    }
    for (float& v : mid) v += lift_eps;
    for (int u = 0; u < m; ++u) {
      const int idx = grid.inside_points[u];
      const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
      if (gi >= 0 && gj >= 0 && gi < grid_n && gj < grid_n) {
        float& f = front_so_far[size_t(gj) * grid_n + gi];
        f = std::max(f, mid[u] + half[u]);
      }
    }
    rep.seconds_solve += Since(tsolve);

    // --- Step 5: the closed mesh. Front and back vertices per inside point, one shared vertex
    // per contour crossing; marching squares cells fan-triangulated.
    auto tmesh = Clock::now();
    const int body_index = static_cast<int>(asset.bodies.size());
    const int first_face = static_cast<int>(mesh.faces.size());
    std::vector<int> front_id(m), back_id(m);
    for (int u = 0; u < m; ++u) {
      const int idx = grid.inside_points[u];
      const int gi = grid.i0 + idx % grid.w, gj = grid.j0 + idx / grid.w;
      const double cu = gi * g + 0.5, cv = gj * g + 0.5;
      const Eigen::Vector2f xy = to_object(cu, cv);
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
      const Eigen::Vector2f xy = to_object(cu, cv);
      id = static_cast<int>(mesh.positions.size());
      mesh.positions.emplace_back(xy.x(), xy.y(), mid[u]);
      mesh.uvs.emplace_back(float(cu), float(cv));
      return id;
    };
    // Corners of a cell in walking order (right, down, left, up between them), and the
    // direction from corner k to corner k+1.
    constexpr int kCornerDx[4] = {0, 1, 1, 0}, kCornerDy[4] = {0, 0, 1, 1};
    constexpr int kWalkDir[4] = {0, 1, 2, 3};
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
            const int c = corner_u[k] >= 0 ? crossing_vertex(corner_u[k], kWalkDir[k])
                                           : crossing_vertex(corner_u[next], (kWalkDir[k] + 2) % 4);
            poly_front.push_back(c);
            poly_back.push_back(c);
          }
        }
        for (size_t k = 1; k + 1 < poly_front.size(); ++k) {
          mesh.faces.emplace_back(poly_front[0], poly_front[k], poly_front[k + 1]);
          mesh.face_back.push_back(0);
          mesh.faces.emplace_back(poly_back[0], poly_back[k + 1], poly_back[k]);
          mesh.face_back.push_back(1);
        }
      }
    }
    mesh.face_body.resize(mesh.faces.size(), body_index);
    if (static_cast<int64_t>(mesh.faces.size()) > options.max_triangles) {
      throw InputError(drawing.doc.source + ": the lifted mesh needs more than " + std::to_string(options.max_triangles) +
                       " triangles (limit --max-triangles; a coarser --grid-px or smaller --size helps)");
    }
    rep.parts[i].triangles = static_cast<int>(mesh.faces.size()) - first_face;
    rep.parts[i].max_half_thickness = max_half;

    // --- Step 6: textures.
    asset.bodies.push_back(ComposeBodyTexture(drawing, label, members[label], options.back, hidden_on[label]));
    rep.seconds_mesh += Since(tmesh);
  }
  for (const Eigen::Vector3f& p : mesh.positions) asset.bounding_radius = std::max<double>(asset.bounding_radius, p.norm());
  spdlog::info("lift: {} bodies, {} triangles, bounding radius {:.3f}", asset.bodies.size(), mesh.faces.size(),
               asset.bounding_radius);
  return asset;
}

}  // namespace svg360
