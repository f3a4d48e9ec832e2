// The object model's mesh: front and back sheets over the lift grid, sealed at the outline.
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
  // `silhouette`: the drawing as one layer (WholeDrawing), the outside the outline is measured against.
  ObjectMesher(const Drawing& drawing, const Layer& silhouette, const std::vector<int>& front_owner,
               const std::vector<int>& back_owner, const BodyGrid& grid, const std::vector<float>& half,
               const LiftFrame& frame, Mesh& mesh, float merge_tolerance, float z_offset = 0)
      : drawing_(drawing), owner_{&front_owner, &back_owner}, grid_(grid), half_(half), frame_(frame), mesh_(mesh),
        merge_tolerance_(merge_tolerance), z_offset_(z_offset), silhouette_layer_(silhouette),
        silhouette_(silhouette_layer_) {}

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
    if (it == samplers_.end())
      it = samplers_.emplace(label, LayerSampler(drawing_.layers[label - 1], drawing_.parts[label - 1].fades)).first;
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
  Layer silhouette_layer_;
  LayerSampler silhouette_;
  std::vector<int> point_vertex_[2];
  std::map<int64_t, int> edges_;
  std::map<int, LayerSampler> samplers_;
};

}  // namespace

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

Layer WholeDrawing(const Drawing& drawing, const std::vector<uint8_t>& glow_on_top) {
  Layer whole;
  whole.roi = cv::Rect(0, 0, drawing.raster.cols, drawing.raster.rows);
  whole.rgba = drawing.raster;
  if (std::none_of(drawing.parts.begin(), drawing.parts.end(), [](const Part& p) { return p.fades; })) return whole;
  // 1 - the union of the layers' alpha (a part that fades: 1 wherever it paints), glows on top left out.
  cv::Mat clear(whole.roi.size(), CV_32F, cv::Scalar(1));
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (i < glow_on_top.size() && glow_on_top[i]) continue;
    const Layer& layer = drawing.layers[i];
    const bool fades = drawing.parts[i].fades;
    for (int y = 0; y < layer.roi.height; ++y)
      for (int x = 0; x < layer.roi.width; ++x) {
        const uint8_t a = layer.rgba.at<cv::Vec4b>(y, x)[3];
        clear.at<float>(layer.roi.y + y, layer.roi.x + x) *= fades ? (a > 0 ? 0.f : 1.f) : 1.f - a / 255.f;
      }
  }
  whole.rgba = drawing.raster.clone();
  for (int y = 0; y < clear.rows; ++y)
    for (int x = 0; x < clear.cols; ++x)
      whole.rgba.at<cv::Vec4b>(y, x)[3] = cv::saturate_cast<uint8_t>((1.f - clear.at<float>(y, x)) * 255.f);
  return whole;
}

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

void MeshObject(const Drawing& drawing, const LiftFrame& frame, const ObjectField& field,
                const std::vector<Limb>& limbs, const std::vector<uint8_t>& glow_on_top, float merge_tolerance,
                const std::function<int(int)>& body_index, Mesh& mesh) {
  const Layer silhouette = WholeDrawing(drawing, glow_on_top);
  std::vector<int> main_front = field.owner, main_back = field.back_owner;
  for (const Limb& limb : limbs)
    for (size_t k = 0; k < main_front.size(); ++k)
      if (limb.owner[k]) main_front[k] = main_back[k] = 0;
  ObjectMesher(drawing, silhouette, main_front, main_back, field.grid, field.half, frame, mesh, merge_tolerance).Run(body_index);
  for (const Limb& limb : limbs) {
    const BodyGrid limb_grid = ObjectGrid(limb.owner, frame);
    const std::vector<float> limb_half = RoundHalfThickness(limb_grid, frame.spacing);  // a tube
    for (float side : {1.f, -1.f})
      ObjectMesher(drawing, silhouette, limb.owner, limb.owner, limb_grid, limb_half, frame, mesh, merge_tolerance, side * limb.offset)
          .Run(body_index);
  }
}

}  // namespace svg360::lift_internal
