// --depth-model parts: each body inflated on its own mask, attached to the bodies under it.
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

}  // namespace

void LiftBodyOnItsOwn(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame, const InflateOptions& options,
                      ShapePrior shape, float cap, float slab_half, int i, std::vector<float>& front_so_far,
                      LiftReport& rep, Asset3D& asset) {
  const float lift_eps = 1.0f / frame.size;  // a later body floats one pixel above the surface it sits on
  const int label = i + 1;
  const Layer& layer = drawing.layers[i];
  const LayerSampler sample(layer, drawing.parts[i].fades);
  auto tsolve = Clock::now();
  const BodyGrid grid = GridOver(layer.roi, sample, frame.g);
  if (grid.inside_points.empty()) return;  // thinner than the grid: nothing to inflate
  const auto crossing = ContourCrossings(grid, sample, frame.g);
  rep.parts[i].shape = shape;
  std::vector<float> half = HalfThickness(shape, grid, crossing, frame, options, cap, slab_half, false);
  for (float& h : half) h *= plan.depth_scale[i];  // --part-depth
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

void LiftBodiesOnTheirOwn(const Drawing& drawing, const BodyPlan& plan, const LiftFrame& frame,
                          const InflateOptions& options, const std::function<ShapePrior(int)>& body_shape, float cap,
                          float slab_half, LiftReport& rep, Asset3D& asset) {
  std::vector<float> front_so_far(size_t(frame.n) * frame.n, kNoSurface);
  const int n = static_cast<int>(drawing.parts.size());
  Progress progress("lift: inflate bodies", n);
  for (int i = 0; i < n; ++i) {
    progress.Tick();
    if (plan.root[i] != 0 || drawing.layers[i].roi.area() == 0) continue;
    LiftBodyOnItsOwn(drawing, plan, frame, options, body_shape(i), cap, slab_half, i, front_so_far, rep, asset);
  }
}

}  // namespace svg360::lift_internal
