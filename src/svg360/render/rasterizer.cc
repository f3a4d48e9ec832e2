#include "svg360/render/rasterizer.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#define SVG360_AVX2_KERNEL 1
#include <immintrin.h>
#endif

#include "svg360/render/fast_math.h"
#include "svg360/render/splat.h"
#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360 {

namespace {

constexpr int kSubBits = 8;  // fixed-point sub-sample precision for the edge functions
constexpr int64_t kOne = int64_t{1} << kSubBits;

struct ScreenVertex {
  int64_t x, y;  // fixed point, sample space
  double fx, fy; // float, sample space
  float z;
};

// Samples past the end of a tile's buffers that the AVX2 span may read and write back.
constexpr size_t kSpanPad = 8;

// The samples of one tile of a view: depth and the index of the visible face seen there
// (-1 = none), or its sample word (SurfaceReader::Words). Tiles are cache-sized, so a view
// never holds a full-resolution sample buffer.
struct TileBuffer {
  cv::Rect rect;  // in samples
  std::vector<float> depth;
  std::vector<int> face;
  void Reset(const cv::Rect& r) {
    rect = r;
    depth.assign(size_t(r.area()) + kSpanPad, std::numeric_limits<float>::infinity());
    face.assign(size_t(r.area()) + kSpanPad, -1);
  }
};

int64_t Edge(const ScreenVertex& a, const ScreenVertex& b, int64_t px, int64_t py) {
  return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

// Top-left style ownership: of the two triangles sharing an edge (traversed in opposite
// directions), exactly one owns samples lying exactly on it.
bool OwnsEdge(const ScreenVertex& a, const ScreenVertex& b) {
  const int64_t dy = b.y - a.y, dx = b.x - a.x;
  return dy > 0 || (dy == 0 && dx < 0);
}

// A face set up once per view for the edge-function loop: oriented counter-clockwise on screen,
// each edge function E_k(x, y) = c_k + a_k x + b_k y over sample indices (fixed point, exact), a
// sample inside when E_k > limit_k for all three (the limits carry the ownership rule), its
// depth the barycentric blend of the vertex depths.
struct TriangleSetup {
  // Left unset: SelectVisibleFaces emplaces one per visible face and SetUpTriangle writes every
  // member; value-initialising the 152 bytes first (rep stos) was a fifth of that loop.
  TriangleSetup() {}
  int64_t c[3], a[3], b[3], limit[3];
  double z[3], inv_area;
  double z_step;  // the depth's change per sample to the right
  cv::Rect box;  // samples, clipped to the view
};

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

bool UseAvx2Kernel() {
#if SVG360_AVX2_KERNEL
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  return has_avx2 && g_raster_kernel.load(std::memory_order_relaxed) == RasterKernel::kAuto;
#else
  return false;
#endif
}

// A texel value, colour and part id, as one comparable word (never 0): FaceTexels::value.
inline uint64_t PackTexel(const cv::Vec4b& rgba, uint16_t label) {
  uint32_t color;
  std::memcpy(&color, rgba.val, sizeof color);
  return (uint64_t{1} << 48) | (uint64_t{label} << 32) | color;
}
inline cv::Vec4b TexelColor(uint64_t texel) {
  cv::Vec4b rgba;
  const uint32_t color = uint32_t(texel);
  std::memcpy(rgba.val, &color, sizeof color);
  return rgba;
}
inline uint16_t TexelLabel(uint64_t texel) { return uint16_t(texel >> 32); }

struct TexelRead {
  cv::Vec3f color;
  int label;
};

// Texture lookup at (u, v) in 0..1 (v down), wrapping as glTF's default sampler does.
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

}  // namespace

void RenderOptions::Check() const {
  CheckOption(supersample >= 1 && supersample <= 8, "--supersample", "must be 1 to 8");
  CheckOption(toon_threshold >= 0 && toon_threshold < 1, "toon threshold", "must be in [0, 1)");
  CheckOption(toon_darken > 0 && toon_darken <= 1, "toon darken", "must be in (0, 1]");
}

namespace {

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

Camera CameraFor(const Asset3D& asset, const ViewAngle& view) {
  return Camera(view, asset.view_size, asset.scale, asset.center.x(), asset.center.y());
}

namespace {

// Every vertex in sample space: fixed point for the edge functions, float for interpolation.
// Into `screen`, reused from view to view (every element is written).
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

// A face's opacity: its body's, or an imported material's alpha.
float FaceOpacity(const Asset3D& asset, int f) {
  return asset.bodies.empty() ? asset.materials[asset.mesh.face_material[f]].base_color[3]
                              : asset.bodies[asset.mesh.face_body[f]].opacity;
}

// The faces a view can see, in face order, each with its slot (the index here): front-facing
// (our meshes are closed, faces counter-clockwise from outside, which is positive area in image
// coordinates, y down), on screen. Imported meshes need not be closed or consistently wound: no
// culling there, the z-buffer decides. See-through faces (opacity < 0.98) are blended over the
// nearest opaque one in a second pass.
struct VisibleFaces {
  std::vector<int> face;                   // slot -> mesh face
  std::vector<TriangleSetup> triangle;     // slot -> its edge functions and box
  std::vector<uint8_t> clear;              // slot -> see-through
};

// Into `out`, whose storage is reused from view to view.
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
    out.clear.push_back(FaceOpacity(asset, int(f)) < 0.98f);
  }
}

// The view cut into square tiles of `tile` samples; per tile, the slots whose box touches it,
// ascending, so depth ties resolve in face order exactly as without tiles.
struct TileBins {
  int tile = 0, columns = 0, rows = 0;
  std::vector<int> start;  // per tile (row-major), + 1 at the end: its range in `slots`
  std::vector<int> slots;
  std::vector<int> cursor;  // BinFaces' scratch
  cv::Rect Rect(int t, int n) const {
    return cv::Rect((t % columns) * tile, (t / columns) * tile, tile, tile) & cv::Rect(0, 0, n, n);
  }
};

// Into `bins`, whose storage is reused from view to view.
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

// What the renderer reads of a surface: per face, everything a sample needs (barycentric set-up,
// texture coordinates, texture, opacity) gathered once per view, so the per-sample read touches
// one record instead of the face, three vertices, three uvs and the body.
class SurfaceReader {
 public:
  SurfaceReader(const Asset3D& asset, const std::vector<ScreenVertex>& screen, const VisibleFaces& visible,
                const Camera& camera, const RenderOptions& options, const FaceTexels& texels)
      : asset_(asset), mesh_(asset.mesh), options_(options), imported_(asset.bodies.empty()),
        to_camera_(camera.ToCamera()) {
    setups_.resize(visible.face.size());
    if (imported_) triangles_.resize(visible.face.size());
    regions_ = TextureRegions(asset);
    solid_.assign(visible.face.size(), 0);
    words_.resize(visible.face.size());
    distinct_ = &texels.distinct;
    CheckInvariant(visible.face.size() < size_t(kSolidWord) && texels.distinct.size() < size_t(kSolidWord),
                   "SurfaceReader: too many faces for the sample words");
    for (size_t slot = 0; slot < visible.face.size(); ++slot) {
      const int f = visible.face[slot];
      const Eigen::Vector3i& face = mesh_.faces[f];
      const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
      FaceSetup& s = setups_[slot];
      s.face = f;
      s.opacity = FaceOpacity(asset, f);
      ScreenTriangle triangle;
      triangle.ax = a.fx;
      triangle.ay = a.fy;
      triangle.bax = b.fx - a.fx;
      triangle.bay = b.fy - a.fy;
      triangle.cax = c.fx - a.fx;
      triangle.cay = c.fy - a.fy;
      triangle.area = triangle.bax * triangle.cay - triangle.bay * triangle.cax;
      if (imported_) {
        triangles_[slot] = triangle;
      } else {
        const TextureRegion& region = regions_[size_t(mesh_.face_body[f]) * 2 + (mesh_.face_back[f] ? 1 : 0)];
        s.texture = PlaneOf(triangle, mesh_.uvs[face[0]], mesh_.uvs[face[1]], mesh_.uvs[face[2]], region);
        // SolidFaceTexels allows half a texel past the face's texture triangle; a sample the
        // fixed-point edges count inside lies within 1/256 sample of the face, which moves its
        // texel by at most that much unless the face is a sliver seen edge-on.
        const TexturePlane& t = s.texture;
        if (std::abs(t.ux) + std::abs(t.uy) < 64 && std::abs(t.vx) + std::abs(t.vy) < 64)
          solid_[slot] = texels.value[size_t(f)];
      }
      words_[slot] = solid_[slot] ? kSolidWord | int(texels.index[size_t(f)]) : int(slot);
    }
  }

  // The opacity of the face in `slot` (VisibleFaces).
  float Opacity(int slot) const { return setups_[slot].opacity; }

  // The value (PackTexel) the face in `slot` shows everywhere, or 0 where it shows several.
  uint64_t SolidTexel(int slot) const { return solid_[slot]; }
  // The one texel value (PackTexel) the face in `slot` shows over the n x n samples from
  // (sx, sy), or 0 where it shows several.
  uint64_t TexelOver(int slot, int sx, int sy, int n) const {
    if (solid_[slot]) return solid_[slot];  // the same everywhere on the face
    const cv::Vec4b* rgba;
    uint16_t label;
    return setups_[slot].texture.UniformOver(sx, sy, n, rgba, label) ? PackTexel(*rgba, label) : 0;
  }
  // What the opaque pass writes per sample on the raw path (RenderView): the face's slot, or,
  // for a face that shows one texel value everywhere, kSolidWord | that value's index in
  // FaceTexels::distinct. Faces showing the same value write the same word, so a pixel whose
  // covered samples all carry one solid word is that value: no distinct-face search and no
  // per-face lookup (most pixels straddle mesh edges inside a flat part).
  static constexpr int kSolidWord = 1 << 30;
  const std::vector<int>& Words() const { return words_; }
  uint64_t SolidValue(int word) const { return (*distinct_)[size_t(word - kSolidWord)]; }
  // TexelOver for a sample word (a slot or a solid word).
  uint64_t TexelOverWord(int word, int sx, int sy, int n) const {
    return word >= kSolidWord ? SolidValue(word) : TexelOver(word, sx, sy, n);
  }

  // Whether RawTexel is the whole read: our own bodies, flat shading.
  bool ReadsRawTexels() const { return !imported_ && options_.shading == Shading::kFlat; }
  // The texel of the face in `slot` at sample (sx, sy) (our bodies): its RGBA and part id.
  void RawTexel(int slot, int sx, int sy, const cv::Vec4b*& rgba, uint16_t& label) const {
    setups_[slot].texture.Read(sx, sy, rgba, label);
  }

  // Colour and part id of the face in `slot` at sample (sx, sy).
  TexelRead Read(int slot, int sx, int sy) const {
    const FaceSetup& s = setups_[slot];
    const double px = sx + 0.5, py = sy + 0.5;
    if (imported_) return ReadImported(s.face, triangles_[size_t(slot)], px, py);
    const cv::Vec4b* t;
    uint16_t label;
    RawTexel(slot, sx, sy, t, label);
    return {Shade(s.face, cv::Vec3f((*t)[0], (*t)[1], (*t)[2])), label};
  }

 private:
  // Our bodies' texture over one face: texel coordinates are affine in the sample indices on a
  // flat triangle under an orthographic camera, so a sample's texel is two multiply-adds per
  // axis from its index (the barycentric blend with two divisions per sample was the single
  // largest cost of a render).
  // One body sheet's texture: its region (texel coordinates) and images, shared by its faces.
  struct TextureRegion {
    int x0 = 0, y0 = 0, width = 1, height = 1;
    const cv::Vec4b* rgba = nullptr;
    const uint16_t* labels = nullptr;
    size_t rgba_stride = 0, label_stride = 0;  // elements per row
  };
  // Per body, its front (2 b) and back (2 b + 1) sheet's region.
  static std::vector<TextureRegion> TextureRegions(const Asset3D& asset) {
    std::vector<TextureRegion> regions;
    for (const BodyTexture& body : asset.bodies)
      for (const bool back : {false, true}) {
        const cv::Mat &rgba = back ? body.back_rgba : body.front_rgba, &labels = back ? body.back_labels : body.front_labels;
        TextureRegion r;
        r.x0 = body.roi.x;
        r.y0 = body.roi.y;
        r.width = body.roi.width;
        r.height = body.roi.height;
        r.rgba = rgba.ptr<cv::Vec4b>();
        r.labels = labels.ptr<uint16_t>();
        r.rgba_stride = rgba.step / sizeof(cv::Vec4b);
        r.label_stride = labels.step / sizeof(uint16_t);
        regions.push_back(r);
      }
    return regions;
  }
  // A face's plane, 56 bytes with the region shared: with the face and opacity one cache line
  // per face (the full region per face made the setups 176 bytes, three lines, and 6 MB a view).
  struct TexturePlane {
    double u0 = 0, ux = 0, uy = 0, v0 = 0, vx = 0, vy = 0;  // texel coordinates at sample (0, 0), per sample step
    const TextureRegion* region = nullptr;
    // The texel sample (sx, sy) shows (clamped into the region): its colour and part id.
    void Read(int sx, int sy, const cv::Vec4b*& color, uint16_t& label) const {
      const auto& [x0, y0, width, height, rgba, labels, rgba_stride, label_stride] = *region;
      const int tx = std::clamp(FloorIndex(u0 + ux * sx + uy * sy) - x0, 0, width - 1);
      const int ty = std::clamp(FloorIndex(v0 + vx * sx + vy * sy) - y0, 0, height - 1);
      color = rgba + size_t(ty) * rgba_stride + size_t(tx);
      label = labels[size_t(ty) * label_stride + size_t(tx)];
    }
    // Whether the n x n samples from (sx, sy) all show one texel value (colour and part id),
    // and which. The texel coordinates are affine in the sample indices, so the samples' texels
    // lie within the span of the four corner samples' (floor and the clamp are monotone); where
    // that span is at most 2 x 2 texels of one value, every sample reads that value. Flat
    // icons are mostly such areas: four reads instead of n^2 (the resolve's largest cost).
    bool UniformOver(int sx, int sy, int n, const cv::Vec4b*& color, uint16_t& label) const {
      const auto& [x0, y0, width, height, rgba, labels, rgba_stride, label_stride] = *region;
      int tx0 = std::numeric_limits<int>::max(), tx1 = -1, ty0 = tx0, ty1 = -1;
      for (int corner = 0; corner < 4; ++corner) {
        const int x = sx + (corner & 1) * (n - 1), y = sy + (corner >> 1) * (n - 1);
        const int tx = std::clamp(FloorIndex(u0 + ux * x + uy * y) - x0, 0, width - 1);
        const int ty = std::clamp(FloorIndex(v0 + vx * x + vy * y) - y0, 0, height - 1);
        tx0 = std::min(tx0, tx);
        tx1 = std::max(tx1, tx);
        ty0 = std::min(ty0, ty);
        ty1 = std::max(ty1, ty);
      }
      if (tx1 - tx0 > 1 || ty1 - ty0 > 1) return false;
      color = rgba + size_t(ty0) * rgba_stride + size_t(tx0);
      label = labels[size_t(ty0) * label_stride + size_t(tx0)];
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          if (rgba[size_t(ty) * rgba_stride + size_t(tx)] != *color || labels[size_t(ty) * label_stride + size_t(tx)] != label)
            return false;
      return true;
    }
  };
  struct FaceSetup {
    TexturePlane texture;  // our bodies
    int face;
    float opacity;
  };
  static_assert(sizeof(FaceSetup) <= 64, "a face's setup fits one cache line");
  // A face on screen: vertex a and the edges a->b, a->c in sample space.
  struct ScreenTriangle {
    double ax = 0, ay = 0, bax = 0, bay = 0, cax = 0, cay = 0, area = 0;
  };

  // The plane through the three vertices' texture coordinates, in sample indices (sample
  // (sx, sy) is at sx + 0.5, sy + 0.5).
  static TexturePlane PlaneOf(const ScreenTriangle& s, const Eigen::Vector2f& t0, const Eigen::Vector2f& t1,
                              const Eigen::Vector2f& t2, const TextureRegion& region) {
    TexturePlane p;
    if (std::abs(s.area) > 1e-12) {
      const double du1 = double(t1.x()) - t0.x(), du2 = double(t2.x()) - t0.x();
      const double dv1 = double(t1.y()) - t0.y(), dv2 = double(t2.y()) - t0.y();
      // d w1 / d(x, y) = (cay, -cax) / area, d w2 / d(x, y) = (-bay, bax) / area.
      p.ux = (s.cay * du1 - s.bay * du2) / s.area;
      p.uy = (s.bax * du2 - s.cax * du1) / s.area;
      p.vx = (s.cay * dv1 - s.bay * dv2) / s.area;
      p.vy = (s.bax * dv2 - s.cax * dv1) / s.area;
    }
    p.u0 = t0.x() + p.ux * (0.5 - s.ax) + p.uy * (0.5 - s.ay);
    p.v0 = t0.y() + p.vx * (0.5 - s.ax) + p.vy * (0.5 - s.ay);
    p.region = &region;
    return p;
  }

  // Barycentric weights of sample centre (px, py), clamped into the face.
  static void Barycentrics(const ScreenTriangle& s, double px, double py, double& w0, double& w1, double& w2) {
    w1 = w2 = 0;
    if (std::abs(s.area) > 1e-12) {
      w1 = ((px - s.ax) * s.cay - (py - s.ay) * s.cax) / s.area;
      w2 = (s.bax * (py - s.ay) - s.bay * (px - s.ax)) / s.area;
    }
    w1 = std::clamp(w1, 0.0, 1.0);
    w2 = std::clamp(w2, 0.0, 1.0 - w1);
    w0 = 1.0 - w1 - w2;
  }

  // --shading toon: faces turned away from the camera past the threshold are darkened.
  cv::Vec3f Shade(int f, const cv::Vec3f& color) const {
    if (options_.shading != Shading::kToon) return color;
    const Eigen::Vector3i& face = mesh_.faces[f];
    const Eigen::Vector3f nrm = (mesh_.positions[face[1]] - mesh_.positions[face[0]])
                                    .cross(mesh_.positions[face[2]] - mesh_.positions[face[0]]);
    const double len = nrm.norm();
    if (len <= 0) return color;
    const double cosine = nrm.cast<double>().dot(to_camera_) / len;
    return cosine < options_.toon_threshold ? cv::Vec3f(color * float(options_.toon_darken)) : color;
  }

  // An imported mesh: material colour x vertex colour x texture (glTF's model).
  TexelRead ReadImported(int f, const ScreenTriangle& s, double px, double py) const {
    double w0, w1, w2;
    Barycentrics(s, px, py, w0, w1, w2);
    const Eigen::Vector3i& face = mesh_.faces[f];
    const MeshMaterial& m = asset_.materials[mesh_.face_material[f]];
    cv::Vec4f factor = m.base_color;
    if (!mesh_.colors.empty()) {
      const Eigen::Vector4f vc = mesh_.colors[face[0]] * float(w0) + mesh_.colors[face[1]] * float(w1) + mesh_.colors[face[2]] * float(w2);
      factor = factor.mul(cv::Vec4f(vc.x(), vc.y(), vc.z(), vc.w()));
    }
    cv::Vec4f c(1, 1, 1, 1);
    if (!m.texture.empty() && !mesh_.texcoords.empty()) {
      const Eigen::Vector2f tc = mesh_.texcoords[face[0]] * float(w0) + mesh_.texcoords[face[1]] * float(w1) +
                                 mesh_.texcoords[face[2]] * float(w2);
      c = SampleMaterialTexture(m, tc.x(), tc.y());
    }
    if (m.linear_factors && factor != cv::Vec4f(1, 1, 1, factor[3])) {
      // sRGB texture -> linear, times the linear factors, back to sRGB (skipped for white
      // factors, such as our own GLB's: a round trip through pow() for nothing).
      const auto to_linear = [](float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); };
      const auto to_srgb = [](float v) { return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f; };
      for (int k = 0; k < 3; ++k) c[k] = to_srgb(std::clamp(to_linear(c[k]) * factor[k], 0.f, 1.f));
    } else {
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] * factor[k], 0.f, 1.f);
    }
    return {Shade(f, cv::Vec3f(c[0], c[1], c[2]) * 255.f), m.part_label > 0 ? m.part_label : 1};
  }

  const Asset3D& asset_;
  const Mesh& mesh_;
  const RenderOptions& options_;
  bool imported_;
  Eigen::Vector3d to_camera_;
  std::vector<FaceSetup> setups_;
  std::vector<ScreenTriangle> triangles_;  // per slot, imported meshes only (barycentrics)
  std::vector<TextureRegion> regions_;     // TextureRegions(asset): the planes point into it
  // Per slot, the value (PackTexel) the face shows everywhere (FaceTexels), else 0: apart from
  // the 64-byte setups (176 before their regions were shared), which the resolve's per-pixel
  // lookups missed in cache.
  std::vector<uint64_t> solid_;
  std::vector<int> words_;                         // per slot: see Words()
  const std::vector<uint64_t>* distinct_ = nullptr;  // FaceTexels::distinct
};

// The two surfaces a sample can show, for one tile: the nearest opaque face, and the nearest
// see-through face in front of it (one layer of blending; only filled where the tile has any).
struct TileLayers {
  TileBuffer opaque, clear;
  bool any_clear = false;
};

// With `words` (SurfaceReader::Words, views with nothing see-through), the opaque layer holds
// each face's word instead of its slot.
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

// What a pixel's samples add up to: colour weighted by coverage, coverage, nearest depth and the
// votes for its label.
struct PixelSum {
  cv::Vec3f color{0, 0, 0};
  float coverage = 0, min_depth = std::numeric_limits<float>::infinity();
  std::vector<std::pair<int, float>> votes;
  void Clear() {
    color = {0, 0, 0};
    coverage = 0;
    min_depth = std::numeric_limits<float>::infinity();
    votes.clear();
  }
  void Vote(int label, float weight) {
    for (auto& v : votes)
      if (v.first == label) {
        v.second += weight;
        return;
      }
    votes.emplace_back(label, weight);
  }
  // The label with the most weight (ties to the one seen first, in scan order).
  int Majority() const {
    int best = 0;
    float best_w = -1;
    for (const auto& v : votes)
      if (v.second > best_w) {
        best_w = v.second;
        best = v.first;
      }
    return best;
  }
};

// Adds sample (sx, sy) of the tile to `sum`; returns the part id it shows (0 = none).
int AddSample(const TileLayers& layers, const SurfaceReader& reader, int sx, int sy, PixelSum& sum) {
  const cv::Rect& rect = layers.opaque.rect;
  const size_t idx = size_t(sy - rect.y) * rect.width + (sx - rect.x);
  const int fo = layers.opaque.face[idx], fc = layers.any_clear ? layers.clear.face[idx] : -1;
  if (fo < 0 && fc < 0) return 0;
  if (fo < 0) {  // see-through over background: straight colour, coverage carries the opacity
    const TexelRead t = reader.Read(fc, sx, sy);
    const float a = reader.Opacity(fc);
    sum.Vote(t.label, 1);
    sum.min_depth = std::min(sum.min_depth, layers.clear.depth[idx]);
    sum.color += t.color * a;
    sum.coverage += a;
    return a > 0.5f ? t.label : 0;
  }
  const TexelRead r = reader.Read(fo, sx, sy);
  cv::Vec3f color = r.color;
  int label = r.label;
  sum.min_depth = std::min(sum.min_depth, layers.opaque.depth[idx]);
  if (fc >= 0) {
    const TexelRead t = reader.Read(fc, sx, sy);
    const float a = reader.Opacity(fc);
    color = t.color * a + color * (1 - a);
    if (a > 0.5f) label = t.label;
    sum.min_depth = std::min(sum.min_depth, layers.clear.depth[idx]);
  }
  sum.Vote(label, 1);
  sum.color += color;
  sum.coverage += 1;
  return label;
}

// One output pixel from its ss x ss samples (all inside the tile): colour averaged by coverage,
// alpha = coverage, depth = the nearest sample's, label = the majority of the samples' labels.
// With keep_samples, writes every sample's part id (0 where it shows none).
void ResolvePixel(const TileLayers& layers, const SurfaceReader& reader, int x, int y, int ss, bool keep_samples,
                  PixelSum& sum, ViewRender& out) {
  sum.Clear();
  for (int sy = y * ss; sy < (y + 1) * ss; ++sy)
    for (int sx = x * ss; sx < (x + 1) * ss; ++sx) {
      const int label = AddSample(layers, reader, sx, sy, sum);
      if (keep_samples) {
        if (out.sample_labels.depth() == CV_8U) out.sample_labels.at<uint8_t>(sy, sx) = uint8_t(label);
        else out.sample_labels.at<uint16_t>(sy, sx) = uint16_t(label);
      }
    }
  if (sum.coverage <= 0) return;
  const float samples = float(ss * ss);
  const cv::Vec3f c = sum.color / sum.coverage;
  out.rgba.at<cv::Vec4b>(y, x) = {cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                  cv::saturate_cast<uint8_t>(c[2]),
                                  cv::saturate_cast<uint8_t>(sum.coverage / samples * 255.f)};
  out.depth.at<float>(y, x) = sum.min_depth;
  out.labels.at<uint16_t>(y, x) = static_cast<uint16_t>(sum.Majority());
}

// A pixel's resolved values: colour averaged over its covered samples, alpha = coverage, depth
// = the nearest sample's, label = the majority of the samples' labels.
void WriteResolvedPixel(int x, int y, const int sum[3], int covered, int samples, float min_depth, uint16_t label,
                        ViewRender& out) {
  const float coverage = float(covered);
  out.rgba.at<cv::Vec4b>(y, x) = {cv::saturate_cast<uint8_t>(float(sum[0]) / coverage),
                                  cv::saturate_cast<uint8_t>(float(sum[1]) / coverage),
                                  cv::saturate_cast<uint8_t>(float(sum[2]) / coverage),
                                  cv::saturate_cast<uint8_t>(coverage / float(samples) * 255.f)};
  out.depth.at<float>(y, x) = min_depth;
  out.labels.at<uint16_t>(y, x) = label;
}

// One pixel of a raw tile, sample by sample: each covered sample's texel summed straight from
// the textures (colours are whole texel values, exact in integers; votes in scan order, as
// ResolvePixel's). The tile holds slots or sample words (SurfaceReader::Words). Id: the type of
// ViewRender::sample_labels' elements (uint8_t where FaceTexels::max_label allows, else uint16_t).
template <class Id>
void ResolveRawPixel(const TileBuffer& tile, const SurfaceReader& reader, int x, int y, int ss, bool keep_samples,
                     ViewRender& out) {
  const cv::Rect& rect = tile.rect;
  // Plain arrays, left unset (std::pair's value-initialising constructor zeroed all 64 for
  // every pixel: 8 % of this function); only the first `kinds` are read.
  uint16_t vote_label[64];
  int vote_count[64];
  int sum[3] = {0, 0, 0}, covered = 0, kinds = 0;
  float min_depth = std::numeric_limits<float>::infinity();
  for (int sy = y * ss; sy < (y + 1) * ss; ++sy) {
    const size_t row = size_t(sy - rect.y) * rect.width;
    Id* kept = keep_samples ? out.sample_labels.ptr<Id>(sy) : nullptr;
    for (int sx = x * ss; sx < (x + 1) * ss; ++sx) {
      const size_t at = row + size_t(sx - rect.x);
      const int slot = tile.face[at];
      if (slot < 0) {
        if (kept) kept[sx] = 0;
        continue;
      }
      cv::Vec4b c;
      uint16_t label;
      if (const uint64_t solid = slot >= SurfaceReader::kSolidWord ? reader.SolidValue(slot) : reader.SolidTexel(slot)) {
        c = TexelColor(solid);
        label = TexelLabel(solid);
      } else {
        const cv::Vec4b* read;
        reader.RawTexel(slot, sx, sy, read, label);
        c = *read;
      }
      if (kept) kept[sx] = Id(label);
      sum[0] += c[0];
      sum[1] += c[1];
      sum[2] += c[2];
      ++covered;
      min_depth = std::min(min_depth, tile.depth[at]);
      int k = 0;
      while (k < kinds && vote_label[k] != label) ++k;
      if (k == kinds) vote_label[kinds] = label, vote_count[kinds++] = 0;
      ++vote_count[k];
    }
  }
  if (covered == 0) return;
  int best = 0;
  for (int k = 1; k < kinds; ++k)
    if (vote_count[k] > vote_count[best]) best = k;
  WriteResolvedPixel(x, y, sum, covered, ss * ss, min_depth, vote_label[best], out);
}

// The faces seen at the samples of one pixel: how many samples show any, the nearest depth
// and the distinct faces (slots), or `many` where there are more than kMax of them.
struct PixelFaces {
  static constexpr int kMax = 6;
  int slot[kMax];
  int count = 0, covered = 0;
  bool many = false;
  float min_depth = std::numeric_limits<float>::infinity();
};

// Always inlined, as GlanceAt: called per pixel from the resolve, whose instantiations (per
// sample-id type) otherwise left them out of line, a call per pixel.
__attribute__((always_inline)) inline PixelFaces FacesOver(const TileBuffer& tile, int x, int y, int ss) {
  const cv::Rect& rect = tile.rect;
  const size_t first = size_t(y * ss - rect.y) * rect.width + size_t(x * ss - rect.x);
  PixelFaces out;
  int covered = 0, count = 0, last = -1;
  float min_depth = out.min_depth;  // locals: kept in registers across the samples
  for (int j = 0; j < ss; ++j)
    for (int i = 0; i < ss; ++i) {
      const size_t idx = first + size_t(j) * rect.width + size_t(i);
      const int slot = tile.face[idx];
      if (slot < 0) continue;
      ++covered;
      min_depth = std::min(min_depth, tile.depth[idx]);
      if (slot == last) continue;
      last = slot;
      int k = 0;
      while (k < count && out.slot[k] != slot) ++k;
      if (k < count) continue;
      if (count == PixelFaces::kMax) out.many = true;
      else out.slot[count++] = slot;
    }
  out.covered = covered;
  out.count = count;
  out.min_depth = min_depth;
  return out;
}

// The texel value (PackTexel) every face seen in the pixel shows over the pixel's samples, or 0
// where they show more than one (each face's texel plane checked over the whole pixel, which
// bounds the samples it covers). Pixels that straddle mesh edges inside a flat part are most of
// a view's pixels (faces are a few pixels across near the outline): one value, no per-sample
// reads.
uint64_t OneTexelOver(const PixelFaces& faces, const SurfaceReader& reader, int x, int y, int ss) {
  if (faces.many || faces.count == 0) return 0;
  const uint64_t value = reader.TexelOverWord(faces.slot[0], x * ss, y * ss, ss);
  for (int k = 1; k < faces.count && value; ++k)
    if (reader.TexelOverWord(faces.slot[k], x * ss, y * ss, ss) != value) return 0;
  return value;
}

// Pixel (x, y) whose covered samples all show `texel`: their mean is the value (what
// WriteResolvedPixel's sums give), alpha their share; with keep_samples, its samples' part ids.
template <class Id>
void WriteOneTexelPixel(const TileBuffer& tile, int x, int y, int ss, int covered, float min_depth, uint64_t texel,
                        bool keep_samples, ViewRender& out) {
  const int n = ss * ss, k = covered;
  const cv::Vec4b c = TexelColor(texel);
  const uint16_t label = TexelLabel(texel);
  out.rgba.at<cv::Vec4b>(y, x) = {c[0], c[1], c[2], cv::saturate_cast<uint8_t>(float(k) / float(n) * 255.f)};
  out.depth.at<float>(y, x) = min_depth;
  out.labels.at<uint16_t>(y, x) = label;
  if (!keep_samples) return;
  const cv::Rect& rect = tile.rect;
  for (int sy = y * ss; sy < (y + 1) * ss; ++sy) {
    Id* kept = out.sample_labels.ptr<Id>(sy) + x * ss;
    if (k == n) {
      std::fill_n(kept, ss, Id(label));
      continue;
    }
    const int* slot = tile.face.data() + size_t(sy - rect.y) * rect.width + size_t(x * ss - rect.x);
    for (int i = 0; i < ss; ++i) kept[i] = slot[i] < 0 ? 0 : Id(label);
  }
}

// A pixel's samples at a glance, without branches: how many are covered, their nearest depth
// (uncovered samples hold +inf) and, where every covered sample carries the same solid word
// (SurfaceReader::Words), that word (else -1). As unsigned numbers the uncovered -1 is the
// largest word, so the covered samples carry one word exactly when their unsigned minimum is
// their signed maximum. kSs: samples per pixel side (0: `ss`, at run time).
struct PixelGlance {
  int covered = 0;
  float min_depth = 0;
  int solid_word = -1;
};

template <int kSs>
__attribute__((always_inline)) inline PixelGlance GlanceAt(const TileBuffer& tile, int x, int y, int run_time_ss) {
  const int ss = kSs ? kSs : run_time_ss;
  const cv::Rect& rect = tile.rect;
  const size_t first = size_t(y * ss - rect.y) * rect.width + size_t(x * ss - rect.x);
  uint32_t low = std::numeric_limits<uint32_t>::max();
  int high = -1, covered = 0;
  float min_depth = std::numeric_limits<float>::infinity();
  for (int j = 0; j < ss; ++j)
    for (int i = 0; i < ss; ++i) {
      const size_t at = first + size_t(j) * rect.width + size_t(i);
      const int word = tile.face[at];
      low = std::min(low, uint32_t(word));
      high = std::max(high, word);
      covered += word >= 0;
      min_depth = std::min(min_depth, tile.depth[at]);
    }
  PixelGlance glance;
  glance.covered = covered;
  glance.min_depth = min_depth;
  glance.solid_word = high >= SurfaceReader::kSolidWord && low == uint32_t(high) ? high : -1;
  return glance;
}

#if SVG360_AVX2_KERNEL
// Pixels x .. x + 7 of row y at 3 x 3 samples, when every one of their 72 samples carries the
// same solid word or none (background: 28 % of the pixels of the tiles the penguin's faces
// touch): that value at full coverage, with each pixel's nearest depth taken in the
// scalar scan order (a sample column deinterleaved per lane, then std::min's rule: a later
// sample wins only when strictly nearer), so the same bytes as GlanceAt and
// WriteOneTexelPixel. Returns false, writing nothing, otherwise. Part interiors are long runs
// of such blocks.
// Sets the 24 sample ids of row `row` from sample column x * 3 (eight pixels at 3 x 3) to `id`.
__attribute__((target("avx2"))) inline void SetBlockRow(ViewRender& out, int row, int x, uint16_t id, uint8_t) {
  uint8_t* kept = out.sample_labels.ptr<uint8_t>(row) + x * 3;
  _mm_storeu_si128(reinterpret_cast<__m128i*>(kept), _mm_set1_epi8(char(id)));
  _mm_storel_epi64(reinterpret_cast<__m128i*>(kept + 16), _mm_set1_epi8(char(id)));
}
__attribute__((target("avx2"))) inline void SetBlockRow(ViewRender& out, int row, int x, uint16_t id, uint16_t) {
  uint16_t* kept = out.sample_labels.ptr<uint16_t>(row) + x * 3;
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(kept), _mm256_set1_epi16(short(id)));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(kept + 16), _mm_set1_epi16(short(id)));
}

template <class Id>
__attribute__((target("avx2"))) bool ResolveSolidBlockAvx2(const TileBuffer& tile, const SurfaceReader& reader, int x,
                                                          int y, bool keep_samples, ViewRender& out) {
  constexpr int ss = 3;
  const cv::Rect& rect = tile.rect;
  const size_t first = size_t(y * ss - rect.y) * rect.width + size_t(x * ss - rect.x);
  const int word = tile.face[first];
  if (word >= 0 && word < SurfaceReader::kSolidWord) return false;
  const __m256i expected = _mm256_set1_epi32(word);
  __m256i same = _mm256_set1_epi32(-1);
  for (int j = 0; j < ss; ++j) {
    const int* row = tile.face.data() + first + size_t(j) * rect.width;
    for (int k = 0; k < 3; ++k)
      same = _mm256_and_si256(same, _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 8 * k)), expected));
  }
  if (_mm256_movemask_epi8(same) != -1) return false;
  if (word < 0) {  // background (the view's images start blank): only the samples' part ids
    if (keep_samples)
      for (int j = 0; j < ss; ++j) SetBlockRow(out, y * ss + j, x, 0, Id());
    return true;
  }
  // Nearest depth per pixel: samples (row j, column i) in scan order.
  __m256 nearest = _mm256_setzero_ps();
  for (int j = 0; j < ss; ++j) {
    const float* row = tile.depth.data() + first + size_t(j) * rect.width;
    const __m256 a = _mm256_loadu_ps(row), b = _mm256_loadu_ps(row + 8), c = _mm256_loadu_ps(row + 16);
    // Column i of the eight pixels: samples 3 p + i, gathered by two blends and a permute.
    const __m256 column[3] = {
        _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0b10010010), c, 0b00100100),
                                 _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5)),
        _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0b00100100), c, 0b01001001),
                                 _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6)),
        _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(a, b, 0b01001001), c, 0b10010010),
                                 _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7))};
    for (int i = 0; i < 3; ++i)  // min_ps(s, m) is s < m ? s : m, as std::min(m, s)
      nearest = j == 0 && i == 0 ? column[0] : _mm256_min_ps(column[i], nearest);
  }
  const uint64_t texel = reader.SolidValue(word);
  const uint16_t label = TexelLabel(texel);
  const uint32_t color = (uint32_t(texel) & 0x00ffffffu) | 0xff000000u;  // RGB, alpha 255 (memory order)
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.rgba.ptr<cv::Vec4b>(y) + x), _mm256_set1_epi32(int(color)));
  _mm256_storeu_ps(out.depth.ptr<float>(y) + x, nearest);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out.labels.ptr<uint16_t>(y) + x), _mm_set1_epi16(short(label)));
  if (keep_samples)
    for (int j = 0; j < ss; ++j) SetBlockRow(out, y * ss + j, x, label, Id());
  return true;
}
#endif

// The usual tile (our own bodies, flat shading, nothing see-through). A pixel whose faces all
// show one texel value is that value over its covered samples (the same sums the samples would
// give): eight at once where one solid word or none covers them (ResolveSolidBlockAvx2), else
// at a glance (one solid word), else face by face (FacesOver); the others are resolved sample
// by sample. Counted on the penguin: 30 % of covered pixels lie in one face,
// 47 % in two, 13 % in three; the glance takes 79 % of them (teapot 77 %, cake 79 %), without
// the distinct-face search and its mispredicted branches.
template <int kSs, class Id>
void ResolveRawTileWith(const TileLayers& layers, const SurfaceReader& reader, int run_time_ss, bool keep_samples,
                        ViewRender& out) {
  const int ss = kSs ? kSs : run_time_ss;
  const TileBuffer& tile = layers.opaque;
  const cv::Rect& rect = tile.rect;
  [[maybe_unused]] const bool blocks = kSs == 3 && UseAvx2Kernel();
  const int x_end = (rect.x + rect.width) / ss;
  for (int y = rect.y / ss; y < (rect.y + rect.height) / ss; ++y)
    for (int x = rect.x / ss, block_end = x; x < x_end; ++x) {
#if SVG360_AVX2_KERNEL
      // Eight pixels at once where one solid word (or none) covers all their samples; else eight
      // one by one (block_end), so each block is tried once.
      if (blocks && x >= block_end && x + 8 <= x_end) {
        if (ResolveSolidBlockAvx2<Id>(tile, reader, x, y, keep_samples, out)) {
          x += 7;
          continue;
        }
        block_end = x + 8;
      }
#endif
      const PixelGlance glance = GlanceAt<kSs>(tile, x, y, ss);
      if (glance.covered == 0) {  // background
        if (keep_samples)
          for (int sy = y * ss; sy < (y + 1) * ss; ++sy) std::fill_n(out.sample_labels.ptr<Id>(sy) + x * ss, ss, Id(0));
        continue;
      }
      if (glance.solid_word >= 0) {
        WriteOneTexelPixel<Id>(tile, x, y, ss, glance.covered, glance.min_depth, reader.SolidValue(glance.solid_word),
                               keep_samples, out);
        continue;
      }
      const PixelFaces faces = FacesOver(tile, x, y, ss);
      const uint64_t texel = OneTexelOver(faces, reader, x, y, ss);
      if (texel) WriteOneTexelPixel<Id>(tile, x, y, ss, faces.covered, faces.min_depth, texel, keep_samples, out);
      else ResolveRawPixel<Id>(tile, reader, x, y, ss, keep_samples, out);
    }
}

template <class Id>
void ResolveRawTileAs(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, ViewRender& out) {
  if (ss == 3) ResolveRawTileWith<3, Id>(layers, reader, ss, keep_samples, out);  // the default: unrolled
  else ResolveRawTileWith<0, Id>(layers, reader, ss, keep_samples, out);
}
void ResolveRawTile(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, ViewRender& out) {
  if (out.sample_labels.depth() == CV_8U) ResolveRawTileAs<uint8_t>(layers, reader, ss, keep_samples, out);
  else ResolveRawTileAs<uint16_t>(layers, reader, ss, keep_samples, out);
}

// Tiles of 64 x 64 pixels: at 3 x 3 samples a tile's depth and face buffers (288 KiB) stay in
// the 1 MiB L2, where a whole view's (32 MiB at 670 px) was written and page-faulted for every
// view. 32 px tiles split 40 % more faces across tiles (the penguin: 46 k face-tile pairs per
// view for 33 k faces); 64 px rendered 2.5 % faster (cake and penguin, alternating, same
// bytes), 128 px no faster.
constexpr int kTilePixels = 64;

// RenderView's per-view buffers, kept by each thread from view to view.
struct RenderScratch {
  std::vector<ScreenVertex> screen;
  VisibleFaces visible;
  TileBins bins;
  TileLayers layers;
  bool in_use = false;
};
struct ScratchLease {
  explicit ScratchLease(RenderScratch& s) : scratch(s) { scratch.in_use = true; }
  ~ScratchLease() { scratch.in_use = false; }
  RenderScratch& scratch;
};

ViewRender BlankView(const Camera& camera, int ss, bool keep_samples, int sample_id_type) {
  const int size = camera.size();
  ViewRender out;
  out.view = camera.view();
  // Filled by memset and fill_n: cv::Mat::setTo copies a Scalar's pattern piece by piece (with
  // the background tiles' clearing, 1.4 % of a run).
  out.rgba.create(size, size, CV_8UC4);
  out.labels.create(size, size, CV_16U);
  out.depth.create(size, size, CV_32F);
  std::memset(out.rgba.data, 0, out.rgba.total() * out.rgba.elemSize());
  std::memset(out.labels.data, 0, out.labels.total() * out.labels.elemSize());
  std::fill_n(out.depth.ptr<float>(), out.depth.total(), std::numeric_limits<float>::infinity());
  out.supersample = ss;
  // Not cleared here: ResolvePixel writes every sample of a tile with faces, RenderView clears
  // the others (the buffer is 9 x a view's pixels; writing it twice was 7 % of a run).
  if (keep_samples) out.sample_labels.create(size * ss, size * ss, sample_id_type);
  return out;
}

}  // namespace

void SetRasterKernel(RasterKernel kernel) { g_raster_kernel.store(kernel, std::memory_order_relaxed); }

// The z-buffer renderer, per view: project, keep the faces the view sees, bin them into tiles,
// then per tile rasterize (opaque, then see-through) and resolve its pixels.
ViewRender RenderView(const Asset3D& asset, const Camera& camera, const RenderOptions& options,
                      const FaceTexels* texels) {
  options.Check();
  if (IsGaussianAsset(asset)) return SplatView(asset.gaussians, camera, options);
  const FaceTexels own = texels ? FaceTexels{} : SolidFaceTexels(asset);
  const int size = camera.size(), ss = options.supersample, n = size * ss;
  // A thread's views share one set of per-view buffers (megabytes each) instead of allocating
  // and freeing them per view: median peak memory on the dev set 125 -> 87 MiB (svg360 bench),
  // the same time. A nested call on the same thread (none today) takes buffers of its own.
  thread_local RenderScratch thread_scratch;
  RenderScratch own_scratch;
  RenderScratch& scratch = thread_scratch.in_use ? own_scratch : thread_scratch;
  const ScratchLease lease(scratch);
  std::vector<ScreenVertex>& screen = scratch.screen;
  VisibleFaces& visible = scratch.visible;
  TileBins& bins = scratch.bins;
  ProjectVertices(asset.mesh, camera, ss, screen);
  SelectVisibleFaces(asset, screen, n, visible);
  const SurfaceReader reader(asset, screen, visible, camera, options, texels ? *texels : own);
  BinFaces(visible, n, kTilePixels * ss, bins);

  const FaceTexels& surface_texels = texels ? *texels : own;
  ViewRender out = BlankView(camera, ss, options.keep_samples, surface_texels.max_label <= 255 ? CV_8U : CV_16U);
  // Sample words where every tile takes the raw resolve; slots where some see-through face
  // sends a tile through the general one (ResolvePixel reads slots).
  const bool any_clear = std::find(visible.clear.begin(), visible.clear.end(), 1) != visible.clear.end();
  const int* words = reader.ReadsRawTexels() && !any_clear ? reader.Words().data() : nullptr;
  TileLayers& layers = scratch.layers;
  PixelSum sum;
  for (int t = 0; t < bins.columns * bins.rows; ++t) {
    if (bins.start[t] == bins.start[t + 1]) {  // nothing there: background
      if (options.keep_samples) {
        const cv::Rect r = bins.Rect(t, n);
        for (int y = r.y; y < r.y + r.height; ++y)
          std::memset(out.sample_labels.ptr(y) + r.x * out.sample_labels.elemSize(), 0, size_t(r.width) * out.sample_labels.elemSize());
      }
      continue;
    }
    RasterizeTile(bins, t, n, visible, words, layers);
    if (!layers.any_clear && reader.ReadsRawTexels()) {
      ResolveRawTile(layers, reader, ss, options.keep_samples, out);
      continue;
    }
    const cv::Rect rect = layers.opaque.rect;
    for (int y = rect.y / ss; y < (rect.y + rect.height) / ss; ++y)
      for (int x = rect.x / ss; x < (rect.x + rect.width) / ss; ++x)
        ResolvePixel(layers, reader, x, y, ss, options.keep_samples, sum, out);
  }
  return out;
}

std::vector<ViewRender> RenderViews(const Asset3D& asset, const std::vector<ViewAngle>& views,
                                    const RenderOptions& options) {
  options.Check();
  std::vector<ViewRender> out(views.size());
  const FaceTexels texels = SolidFaceTexels(asset);
  Progress progress("render: views", static_cast<int>(views.size()));
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    out[i] = RenderView(asset, CameraFor(asset, views[i]), options, &texels);
    progress.Tick();
  });
  return out;
}

}  // namespace svg360
