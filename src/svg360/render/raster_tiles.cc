#include "svg360/render/raster_tiles.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "svg360/render/fast_math.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/error.h"

namespace svg360::raster {

namespace {

int64_t Edge(const ScreenVertex& a, const ScreenVertex& b, int64_t px, int64_t py) {
  return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

// Top-left style ownership: of the two triangles sharing an edge (traversed in opposite
// directions), exactly one owns samples lying exactly on it.
bool OwnsEdge(const ScreenVertex& a, const ScreenVertex& b) {
  const int64_t dy = b.y - a.y, dx = b.x - a.x;
  return dy > 0 || (dy == 0 && dx < 0);
}


// Returns false for a face with no area.
bool SetUpTriangle(ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, const cv::Rect& box, TriangleSetup& t) {
  int64_t area = Edge(v0, v1, v2.x, v2.y);
  if (area == 0) return false;
  if (area < 0) {
    std::swap(v1, v2);
    area = -area;
  }
  const ScreenVertex* v[3] = {&v0, &v1, &v2};
  const int64_t half = kOne / 2;
  for (int k = 0; k < 3; ++k) {
    // Edge k runs from vertex k+1 to k+2, opposite vertex k (whose weight it is).
    const ScreenVertex &p = *v[(k + 1) % 3], &q = *v[(k + 2) % 3];
    t.a[k] = -(q.y - p.y) * kOne;
    t.b[k] = (q.x - p.x) * kOne;
    t.c[k] = Edge(p, q, half, half);
    t.limit[k] = OwnsEdge(p, q) ? -1 : 0;
    t.z[k] = double(v[k]->z);
  }
  t.inv_area = 1.0 / double(area);
  t.z_step = (double(t.a[0]) * t.z[0] + double(t.a[1]) * t.z[1] + double(t.a[2]) * t.z[2]) * t.inv_area;
  t.box = box;
  return true;
}

// floor(n / d) for d > 0.
inline int64_t FloorDiv(int64_t n, int64_t d) {
  const int64_t q = n / d;
  return q - ((n % d != 0) & (n < 0));
}

// One edge of a triangle walked row by row: the samples i of a row (from the clipped box's left)
// where E(i) = row + a i > limit form i >= floor(N / a) + 1 (a > 0) or i < -floor(N / -a)
// (a < 0), N = limit - row. N drops by b each row, so its quotient and remainder are carried
// with one subtraction and a carry instead of a division: exact (the same samples as the
// per-sample test, which mispredicted at both ends of every row; rows are ~4 samples long) and
// a few instructions per row.
struct EdgeWalk {
  int sign = 0;             // of a: +1 bounds the span from the left, -1 from the right, 0 all or none
  int64_t q = 0, r = 0;     // N = q |a| + r, 0 <= r < |a| (sign != 0); N itself when sign == 0
  int64_t step_q = 0, step_r = 0, divisor = 1;  // b = step_q |a| + step_r
  EdgeWalk(int64_t row, int64_t a, int64_t b, int64_t limit) {
    const int64_t n = limit - row;
    sign = a > 0 ? 1 : a < 0 ? -1 : 0;
    if (sign == 0) {
      q = n;
      step_q = b;
      return;
    }
    divisor = a > 0 ? a : -a;
    q = FloorDiv(n, divisor);
    r = n - q * divisor;
    step_q = FloorDiv(b, divisor);
    step_r = b - step_q * divisor;
  }
  // Narrows [begin, end) to this edge's inside on the current row.
  void Clip(int& begin, int& end) const {
    if (sign > 0) begin = int(std::max<int64_t>(begin, std::min<int64_t>(q + 1, end)));
    else if (sign < 0) end = int(std::min<int64_t>(end, std::max<int64_t>(-q, begin)));
    else if (q >= 0) end = begin;  // E = limit - N <= limit on the whole row
  }
  // Branch-free: the carry's sign is data-dependent (about every other row), and its
  // mispredictions were the walk's largest cost. With sign == 0, r and step_r stay 0.
  void NextRow() {
    r -= step_r;
    const int64_t borrow = r >> 63;  // -1 where r went negative
    r += divisor & borrow;
    q += borrow - step_q;
  }
};

// The rows of a set-up triangle inside `tile`: calls span(offset, begin, end, z_row) for every
// row with samples inside, where samples begin..end - 1 from `offset` (in the tile's buffers)
// are the row's inside samples and z_row the depth at sample 0 of the span's frame (depth is
// affine along the row: z_row + z_step i, exact at the row's start). Always inlined, so the
// AVX2 kernel's span (a target("avx2") function) inlines into it.
template <class Span>
__attribute__((always_inline)) inline void ForEachRowSpan(const TriangleSetup& t, const TileBuffer& tile, Span&& span) {
  const cv::Rect r = t.box & tile.rect;
  if (r.empty()) return;
  const cv::Rect& rect = tile.rect;
  int64_t row[3];
  for (int k = 0; k < 3; ++k) row[k] = t.c[k] + t.a[k] * r.x + t.b[k] * r.y;
  EdgeWalk edges[3] = {{row[0], t.a[0], t.b[0], t.limit[0]}, {row[1], t.a[1], t.b[1], t.limit[1]},
                       {row[2], t.a[2], t.b[2], t.limit[2]}};
  for (int y = r.y; y < r.y + r.height; ++y) {
    int begin = 0, end = r.width;
    for (EdgeWalk& e : edges) {
      e.Clip(begin, end);
      e.NextRow();
    }
    if (begin < end) {
      const size_t offset = size_t(y - rect.y) * rect.width + (r.x - rect.x);
      span(offset, begin, end, (double(row[0]) * t.z[0] + double(row[1]) * t.z[1] + double(row[2]) * t.z[2]) * t.inv_area);
    }
    for (int k = 0; k < 3; ++k) row[k] += t.b[k];
  }
}

// Rasterizes one set-up triangle into the samples of `tile` it covers. Where it is the closest
// so far (and, with `closer_than`, closer than that tile's depth: the see-through pass), writes
// its depth and `slot`.
void RasterizeTriangle(const TriangleSetup& t, int slot, TileBuffer& tile, const TileBuffer* closer_than) {
  ForEachRowSpan(t, tile, [&](size_t offset, int begin, int end, double z_row) {
    float* depth = tile.depth.data() + offset;
    int* faces = tile.face.data() + offset;
    if (closer_than) {
      const float* limit = closer_than->depth.data() + offset;
      for (int i = begin; i < end; ++i) {
        const float z = float(z_row + t.z_step * i);
        if (z < depth[i] && z < limit[i]) {
          depth[i] = z;
          faces[i] = slot;
        }
      }
      return;
    }
    for (int i = begin; i < end; ++i) {  // select, not branch: the compiler keeps it branch-free
      const float z = float(z_row + t.z_step * i);
      const bool closer = z < depth[i];
      depth[i] = closer ? z : depth[i];
      faces[i] = closer ? slot : faces[i];
    }
  });
}

#if SVG360_AVX2_KERNEL
// The opaque pass's row span eight samples at a time (AVX2). Spans are ~4.5 samples long, so
// the portable loop's exit was mispredicted on most rows; here a row is one or two iterations
// whatever its length. The same bytes: the depth is the same double multiply-add rounded to
// float (no FMA), the test the same ordered less-than. It reads and writes up to 7 samples past
// the span (their own values written back; TileBuffer keeps kSpanPad samples past its end).
struct Avx2OpaqueSpan {
  const TriangleSetup& t;
  int slot;
  TileBuffer& tile;
  __attribute__((target("avx2"))) void operator()(size_t offset, int begin, int end, double z_row) const {
    float* depth = tile.depth.data() + offset;
    int* faces = tile.face.data() + offset;
    const __m256d step = _mm256_set1_pd(t.z_step), base = _mm256_set1_pd(z_row);
    const __m256d lanes_low = _mm256_setr_pd(0, 1, 2, 3), lanes_high = _mm256_setr_pd(4, 5, 6, 7);
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), ends = _mm256_set1_epi32(end);
    const __m256 slots = _mm256_castsi256_ps(_mm256_set1_epi32(slot));
    for (int i = begin; i < end; i += 8) {
      const __m256d at = _mm256_set1_pd(double(i));
      const __m128 z_low = _mm256_cvtpd_ps(_mm256_add_pd(base, _mm256_mul_pd(step, _mm256_add_pd(at, lanes_low))));
      const __m128 z_high = _mm256_cvtpd_ps(_mm256_add_pd(base, _mm256_mul_pd(step, _mm256_add_pd(at, lanes_high))));
      const __m256 z = _mm256_set_m128(z_high, z_low);
      const __m256 old_depth = _mm256_loadu_ps(depth + i);
      const __m256 old_faces = _mm256_loadu_ps(reinterpret_cast<const float*>(faces + i));
      const __m256i inside = _mm256_cmpgt_epi32(ends, _mm256_add_epi32(lanes, _mm256_set1_epi32(i)));
      const __m256 closer = _mm256_and_ps(_mm256_cmp_ps(z, old_depth, _CMP_LT_OQ), _mm256_castsi256_ps(inside));
      _mm256_storeu_ps(depth + i, _mm256_blendv_ps(old_depth, z, closer));
      _mm256_storeu_ps(reinterpret_cast<float*>(faces + i), _mm256_blendv_ps(old_faces, slots, closer));
    }
  }
};

// Row y of a narrow face (its box `r` in the tile, at most eight samples wide), the samples
// `inside` (32-bit lane masks) z-tested as Avx2OpaqueSpan does: the depth the same double
// multiply-add rounded to float (no FMA), the same ordered less-than; the loads and stores
// reach up to seven samples past the row (kSpanPad), writing back their own values. `row`:
// the three edge functions at the row's first sample, whose blend gives the row's depth.
__attribute__((target("avx2"), always_inline)) inline void NarrowRowZTest(const TriangleSetup& t, int slot,
                                                                          TileBuffer& tile, const cv::Rect& r, int y,
                                                                          const int64_t row[3], __m256i inside) {
  const cv::Rect& rect = tile.rect;
  const size_t offset = size_t(y - rect.y) * rect.width + (r.x - rect.x);
  float* depth = tile.depth.data() + offset;
  int* faces = tile.face.data() + offset;
  const double z_row = (double(row[0]) * t.z[0] + double(row[1]) * t.z[1] + double(row[2]) * t.z[2]) * t.inv_area;
  const __m256d base = _mm256_set1_pd(z_row), step_z = _mm256_set1_pd(t.z_step);
  const __m256 z = _mm256_set_m128(_mm256_cvtpd_ps(_mm256_add_pd(base, _mm256_mul_pd(step_z, _mm256_setr_pd(4, 5, 6, 7)))),
                                   _mm256_cvtpd_ps(_mm256_add_pd(base, _mm256_mul_pd(step_z, _mm256_setr_pd(0, 1, 2, 3)))));
  const __m256 old_depth = _mm256_loadu_ps(depth);
  const __m256 old_faces = _mm256_loadu_ps(reinterpret_cast<const float*>(faces));
  const __m256 closer = _mm256_and_ps(_mm256_cmp_ps(z, old_depth, _CMP_LT_OQ), _mm256_castsi256_ps(inside));
  _mm256_storeu_ps(depth, _mm256_blendv_ps(old_depth, z, closer));
  _mm256_storeu_ps(reinterpret_cast<float*>(faces),
                   _mm256_blendv_ps(old_faces, _mm256_castsi256_ps(_mm256_set1_epi32(slot)), closer));
}

// RasterizeNarrowOpaqueTriangleAvx2 (below) with the edge functions as 32-bit lanes, eight to a
// register instead of two registers of four (half the compares and adds, no packing of the
// 64-bit masks), for a face whose edge functions fit 32 bits over its box: the edge functions
// are affine, so their extremes over the box lie at its corners, which FitsNarrow32 checks.
// Lanes past the box's width may wrap; they are masked off.
bool FitsNarrow32(const int64_t row[3], const TriangleSetup& t, const cv::Rect& r) {
  const auto fits = [](int64_t v) { return v >= std::numeric_limits<int32_t>::min() && v <= std::numeric_limits<int32_t>::max(); };
  for (int k = 0; k < 3; ++k) {
    if (!fits(t.a[k]) || !fits(t.b[k])) return false;  // the steps themselves, as 32-bit lanes
    for (const int64_t corner : {row[k], row[k] + t.a[k] * (r.width - 1), row[k] + t.b[k] * (r.height - 1),
                                 row[k] + t.a[k] * (r.width - 1) + t.b[k] * (r.height - 1)})
      if (!fits(corner)) return false;
  }
  return true;
}

__attribute__((target("avx2"))) void RasterizeNarrow32OpaqueTriangleAvx2(const TriangleSetup& t, int slot,
                                                                        TileBuffer& tile, const cv::Rect& r,
                                                                        const int64_t row_start[3]) {
  int64_t row[3] = {row_start[0], row_start[1], row_start[2]};
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i edge[3], step[3], limit[3];
  for (int k = 0; k < 3; ++k) {
    // E_k(i) = row_k + a_k i: wrapping 32-bit arithmetic, exact where it matters (in the box).
    edge[k] = _mm256_add_epi32(_mm256_set1_epi32(int32_t(row[k])), _mm256_mullo_epi32(_mm256_set1_epi32(int32_t(t.a[k])), lanes));
    step[k] = _mm256_set1_epi32(int32_t(t.b[k]));
    limit[k] = _mm256_set1_epi32(int32_t(t.limit[k]));
  }
  const __m256i in_box = _mm256_cmpgt_epi32(_mm256_set1_epi32(r.width), lanes);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const __m256i inside = _mm256_and_si256(
        _mm256_and_si256(in_box, _mm256_cmpgt_epi32(edge[0], limit[0])),
        _mm256_and_si256(_mm256_cmpgt_epi32(edge[1], limit[1]), _mm256_cmpgt_epi32(edge[2], limit[2])));
    if (!_mm256_testz_si256(inside, inside)) NarrowRowZTest(t, slot, tile, r, y, row, inside);
    for (int k = 0; k < 3; ++k) {
      edge[k] = _mm256_add_epi32(edge[k], step[k]);
      row[k] += t.b[k];
    }
  }
}

// A face whose box in the tile is at most eight samples wide (most faces: the outline band's
// cells are six samples across at 3 x 3), a row in one step: the three edge functions of the
// row's eight samples as 64-bit lanes (E_k(i) = row_k + a_k i, one add of b_k a row), inside
// where all three exceed their limits, the depth and z-test as Avx2OpaqueSpan's. The same
// samples as the edge walk (which is exact), without its set-up: two 64-bit divisions per
// edge per face, more than the rows themselves on faces this small. Lanes past the box's
// width are masked off; the loads and stores reach at most seven samples past the box's row
// (kSpanPad), writing back their own values.
__attribute__((target("avx2"))) void RasterizeNarrowOpaqueTriangleAvx2(const TriangleSetup& t, int slot,
                                                                      TileBuffer& tile, const cv::Rect& r) {
  int64_t row[3];
  for (int k = 0; k < 3; ++k) row[k] = t.c[k] + t.a[k] * r.x + t.b[k] * r.y;
  if (FitsNarrow32(row, t, r)) {
    RasterizeNarrow32OpaqueTriangleAvx2(t, slot, tile, r, row);
    return;
  }
  __m256i low[3], high[3], step[3], limit[3];
  for (int k = 0; k < 3; ++k) {
    const int64_t a = t.a[k], e = row[k];
    low[k] = _mm256_setr_epi64x(e, e + a, e + 2 * a, e + 3 * a);
    high[k] = _mm256_setr_epi64x(e + 4 * a, e + 5 * a, e + 6 * a, e + 7 * a);
    step[k] = _mm256_set1_epi64x(t.b[k]);
    limit[k] = _mm256_set1_epi64x(t.limit[k]);
  }
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i in_box = _mm256_cmpgt_epi32(_mm256_set1_epi32(r.width), lanes);
  // The low 32 bits of each 64-bit lane, low lanes first: 64-bit masks to eight 32-bit ones.
  const __m256i low_halves = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
  for (int y = r.y; y < r.y + r.height; ++y) {
    __m256i inside_low = _mm256_cmpgt_epi64(low[0], limit[0]), inside_high = _mm256_cmpgt_epi64(high[0], limit[0]);
    for (int k = 1; k < 3; ++k) {
      inside_low = _mm256_and_si256(inside_low, _mm256_cmpgt_epi64(low[k], limit[k]));
      inside_high = _mm256_and_si256(inside_high, _mm256_cmpgt_epi64(high[k], limit[k]));
    }
    const __m256i inside = _mm256_and_si256(
        in_box, _mm256_blend_epi32(_mm256_permutevar8x32_epi32(inside_low, low_halves),
                                   _mm256_permutevar8x32_epi32(inside_high, low_halves), 0b11110000));
    if (!_mm256_testz_si256(inside, inside)) NarrowRowZTest(t, slot, tile, r, y, row, inside);
    for (int k = 0; k < 3; ++k) {
      low[k] = _mm256_add_epi64(low[k], step[k]);
      high[k] = _mm256_add_epi64(high[k], step[k]);
      row[k] += t.b[k];
    }
  }
}

__attribute__((target("avx2"))) void RasterizeOpaqueTriangleAvx2(const TriangleSetup& t, int slot, TileBuffer& tile) {
  const cv::Rect r = t.box & tile.rect;
  if (r.empty()) return;
  if (r.width <= 8) {
    RasterizeNarrowOpaqueTriangleAvx2(t, slot, tile, r);
    return;
  }
  ForEachRowSpan(t, tile, Avx2OpaqueSpan{t, slot, tile});
}
#endif

// RasterKernel::kAuto: AVX2 where the CPU has it (asked once).
std::atomic<RasterKernel> g_raster_kernel{RasterKernel::kAuto};

}  // namespace

bool UseAvx2Kernel() {
#if SVG360_AVX2_KERNEL
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  return has_avx2 && g_raster_kernel.load(std::memory_order_relaxed) == RasterKernel::kAuto;
#else
  return false;
#endif
}

void ProjectVertices(const Mesh& mesh, const Camera& camera, int ss, std::vector<ScreenVertex>& screen) {
  if (screen.size() != mesh.positions.size()) screen.resize(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d p = camera.Project(mesh.positions[i].cast<double>());
    ScreenVertex& s = screen[i];
    s.fx = p.x() * ss;
    s.fy = p.y() * ss;
    s.x = RoundHalfAway(s.fx * kOne);
    s.y = RoundHalfAway(s.fy * kOne);
    s.z = float(p.z());
  }
}

float FaceOpacity(const Asset3D& asset, int f) {
  return asset.bodies.empty() ? asset.materials[asset.mesh.face_material[f]].base_color[3]
                              : asset.bodies[asset.mesh.face_body[f]].opacity;
}

bool FaceFades(const Asset3D& asset, int f) { return !asset.bodies.empty() && asset.bodies[asset.mesh.face_body[f]].fades; }

void SelectVisibleFaces(const Asset3D& asset, const std::vector<ScreenVertex>& screen, int n, VisibleFaces& out) {
  const Mesh& mesh = asset.mesh;
  const bool cull = !asset.bodies.empty();
  out.face.clear();
  out.triangle.clear();
  out.clear.clear();
  out.face.reserve(mesh.faces.size() / 2 + 16);  // a closed mesh shows about half its faces
  out.triangle.reserve(mesh.faces.size() / 2 + 16);
  out.clear.reserve(mesh.faces.size() / 2 + 16);
  const cv::Rect view(0, 0, n, n);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
    const int64_t area = Edge(a, b, c.x, c.y);
    if (area == 0 || (cull && area < 0)) continue;
    const int x0 = int(std::min({a.x, b.x, c.x}) >> kSubBits), x1 = int(std::max({a.x, b.x, c.x}) >> kSubBits);
    const int y0 = int(std::min({a.y, b.y, c.y}) >> kSubBits), y1 = int(std::max({a.y, b.y, c.y}) >> kSubBits);
    const cv::Rect box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) & view;
    if (box.empty()) continue;
    SetUpTriangle(a, b, c, box, out.triangle.emplace_back());  // in place: 152 bytes a face
    out.face.push_back(int(f));
    out.clear.push_back(FaceOpacity(asset, int(f)) < 0.98f || FaceFades(asset, int(f)));
  }
}

void BinFaces(const VisibleFaces& faces, int n, int tile, TileBins& bins) {
  bins.tile = tile;
  bins.columns = bins.rows = (n + tile - 1) / tile;
  const size_t tiles = size_t(bins.columns) * bins.rows;
  std::vector<int>& count = bins.start;
  count.assign(tiles + 1, 0);
  // v / tile by a multiply and a shift: exact for v < 2^32 / tile (44 M samples at tile 96),
  // where four integer divisions per face per pass were 4 % of a run.
  const uint64_t reciprocal = (uint64_t(1) << 32) / uint64_t(tile) + 1;
  CheckInvariant(uint64_t(n) < (uint64_t(1) << 32) / uint64_t(tile), "BinFaces: view too large for the tile division");
  const auto tile_of = [&](int v) { return int((uint64_t(v) * reciprocal) >> 32); };
  const auto for_tiles = [&](const cv::Rect& box, auto&& f) {
    const int tx0 = tile_of(box.x), tx1 = tile_of(box.x + box.width - 1);
    for (int ty = tile_of(box.y); ty <= tile_of(box.y + box.height - 1); ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) f(size_t(ty) * bins.columns + tx);
  };
  for (const TriangleSetup& tri : faces.triangle) for_tiles(tri.box, [&](size_t t) { ++count[t + 1]; });
  for (size_t t = 0; t < tiles; ++t) count[t + 1] += count[t];
  bins.slots.resize(size_t(count[tiles]));
  // Filled through a cursor per tile (the starts themselves must stay).
  std::vector<int>& cursor = bins.cursor;
  cursor.assign(count.begin(), count.end() - 1);
  for (size_t s = 0; s < faces.triangle.size(); ++s)
    for_tiles(faces.triangle[s].box, [&](size_t t) { bins.slots[size_t(cursor[t]++)] = int(s); });
}

void RasterizeTile(const TileBins& bins, int t, int n, const VisibleFaces& visible, const int* words,
                   TileLayers& layers) {
  const cv::Rect rect = bins.Rect(t, n);
  layers.opaque.Reset(rect);
  layers.any_clear = false;
  const auto triangle = [&](int slot, TileBuffer& into, const TileBuffer* closer_than) {
    RasterizeTriangle(visible.triangle[slot], slot, into, closer_than);
  };
  [[maybe_unused]] const bool avx2 = UseAvx2Kernel();
  for (int i = bins.start[t]; i < bins.start[t + 1]; ++i) {
    const int slot = bins.slots[i];
    const int written = words ? words[slot] : slot;
    if (visible.clear[slot]) layers.any_clear = true;
#if SVG360_AVX2_KERNEL
    else if (avx2) RasterizeOpaqueTriangleAvx2(visible.triangle[slot], written, layers.opaque);
#endif
    else RasterizeTriangle(visible.triangle[slot], written, layers.opaque, nullptr);
  }
  if (!layers.any_clear) return;
  layers.clear.Reset(rect);
  for (int i = bins.start[t]; i < bins.start[t + 1]; ++i) {
    const int slot = bins.slots[i];
    if (visible.clear[slot]) triangle(slot, layers.clear, &layers.opaque);
  }
}

}  // namespace svg360::raster

namespace svg360 {

void SetRasterKernel(RasterKernel kernel) { raster::g_raster_kernel.store(kernel, std::memory_order_relaxed); }

}  // namespace svg360
