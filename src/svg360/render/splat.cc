#include "svg360/render/splat.h"

#include "svg360/render/fast_math.h"

#include <tbb/parallel_for.h>

#include <bit>
#include <cmath>
#include <limits>
#include <memory>

namespace svg360 {

namespace {

constexpr int kTile = 16;
constexpr float kLowPass = 0.3f;          // px^2 added to the 2D covariance
constexpr float kMaxAlpha = 0.99f;        // the reference's cap
constexpr float kMinAlpha = 1.f / 255.f;  // contributions below are skipped
constexpr float kMinTransmittance = 1e-4f;

struct Splat {
  float x, y, depth;
  float extent_x, extent_y;  // half sides of the 3 sigma box, pixels
  float conic_a, conic_b, conic_c;  // inverse 2D covariance (symmetric: a b; b c)
  float opacity;
  float min_power;  // below this exponent, opacity * exp(power) < 1/255: skipped without exp
  float color[3];  // 0..1
  uint16_t label;
};  // trivial: ProjectSplats leaves the records of Gaussians it does not draw unwritten

// Order-preserving map of a float to uint32 (negative depths included).
uint32_t SortableDepth(float depth) {
  const uint32_t bits = std::bit_cast<uint32_t>(depth);
  return (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
}

// One pixel's front-to-back blend (the reference's: alpha capped at 0.99, stop once the
// transmittance would fall below 1e-4): colour, transmittance, the depth where it crosses 0.5
// and the weight of every part seen.
struct PixelBlend {
  float transmittance = 1.f, median_depth = std::numeric_limits<float>::infinity();
  cv::Vec3f color{0, 0, 0};
  std::vector<std::pair<uint16_t, float>> votes;
  void Clear() {
    transmittance = 1.f;
    median_depth = std::numeric_limits<float>::infinity();
    color = {0, 0, 0};
    votes.clear();
  }
  // Blends splat `s` at `alpha` behind what is there; returns true when the pixel just became
  // opaque (and takes nothing more).
  bool Add(const Splat& s, float alpha) {
    const float next = transmittance * (1 - alpha);
    if (next < kMinTransmittance) return true;  // BlendRow clears the pixel's open bit
    const float weight = alpha * transmittance;
    for (int c = 0; c < 3; ++c) color[c] += s.color[c] * weight;
    bool found = false;
    for (auto& v : votes)
      if (v.first == s.label) v.second += weight, found = true;
    if (!found) votes.emplace_back(s.label, weight);
    if (transmittance >= 0.5f && next < 0.5f) median_depth = s.depth;
    transmittance = next;
    return false;
  }
  void Write(int x, int y, ViewRender& out) const {
    const float coverage = 1 - transmittance;
    if (coverage < kMinAlpha) return;
    const cv::Vec3f c = color / coverage * 255.f;
    out.rgba.at<cv::Vec4b>(y, x) = {cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                    cv::saturate_cast<uint8_t>(c[2]), cv::saturate_cast<uint8_t>(coverage * 255.f)};
    if (coverage < 0.5f) return;
    out.depth.at<float>(y, x) = median_depth;
    uint16_t best = 0;
    float best_weight = -1;
    for (const auto& v : votes)
      if (v.second > best_weight) best_weight = v.second, best = v.first;
    out.labels.at<uint16_t>(y, x) = best;
  }
};

}  // namespace

Eigen::Vector3f GaussianColor(const GaussianCloud& g, size_t index, const Eigen::Vector3f& direction) {
  // Real SH basis constants of the reference (degree 0-3).
  constexpr float C0 = 0.28209479177387814f, C1 = 0.4886025119029199f;
  constexpr float C2[] = {1.0925484305920792f, -1.0925484305920792f, 0.31539156525252005f, -1.0925484305920792f,
                          0.5462742152960396f};
  constexpr float C3[] = {-0.5900435899266435f, 2.890611442640554f, -0.4570457994644658f, 0.3731763325901154f,
                          -0.4570457994644658f, 1.445305721320277f, -0.5900435899266435f};
  const Eigen::Vector3f* sh = &g.sh[index * g.ShCount()];
  Eigen::Vector3f c = C0 * sh[0];
  if (g.sh_degree > 0) {
    const Eigen::Vector3f d = g.sh_frame * direction;
    const float x = d.x(), y = d.y(), z = d.z();
    c += -C1 * y * sh[1] + C1 * z * sh[2] - C1 * x * sh[3];
    if (g.sh_degree > 1) {
      const float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
      c += C2[0] * xy * sh[4] + C2[1] * yz * sh[5] + C2[2] * (2 * zz - xx - yy) * sh[6] + C2[3] * xz * sh[7] +
           C2[4] * (xx - yy) * sh[8];
      if (g.sh_degree > 2) {
        c += C3[0] * y * (3 * xx - yy) * sh[9] + C3[1] * xy * z * sh[10] + C3[2] * y * (4 * zz - xx - yy) * sh[11] +
             C3[3] * z * (2 * zz - 3 * xx - 3 * yy) * sh[12] + C3[4] * x * (4 * zz - xx - yy) * sh[13] +
             C3[5] * z * (xx - yy) * sh[14] + C3[6] * x * (xx - 3 * yy) * sh[15];
      }
    }
  }
  return (c.array() + 0.5f).max(0.f).matrix();
}

namespace {

// Every Gaussian projected for the camera (SVG360 §3.1, the 3DGS reference's EWA splatting):
// its 2D ellipse, colour for the view direction and the tiles its footprint touches.
// Per Gaussian, its splat and tile rectangle are written (and read) only where it is drawn: the
// arrays are left uninitialised, where zeroing them (40 MB a view for 530 k Gaussians) cost as
// much as writing them.
struct ProjectedSplats {
  int tiles_x = 0;
  size_t count = 0;               // Gaussians
  std::unique_ptr<Splat[]> splats;
  std::unique_ptr<int[]> tile_rect;  // x0 y0 x1 y1 (exclusive) per Gaussian
  std::vector<uint32_t> touched;  // tiles per Gaussian, 0 = not drawn
};

ProjectedSplats ProjectSplats(const GaussianCloud& g, const Camera& camera, const RenderOptions& options,
                              uint16_t unlabelled_label) {
  const int size = camera.size();
  const int tiles_x = (size + kTile - 1) / kTile;
  const size_t n = g.size();
  const Eigen::Matrix3f axes = camera.axes().cast<float>();
  const Eigen::Vector3f right = axes.col(0), up = axes.col(1), view_dir = -axes.col(2);
  const float scale = float(camera.scale());
  // Image-plane Jacobian of the orthographic projection (y down).
  Eigen::Matrix<float, 2, 3> jacobian;
  jacobian.row(0) = scale * right.transpose();
  jacobian.row(1) = -scale * up.transpose();
  ProjectedSplats out;
  out.tiles_x = tiles_x;
  out.count = n;
  out.splats.reset(new Splat[n]);  // default-initialised: not zeroed
  out.tile_rect.reset(new int[n * 4]);
  out.touched.assign(n, 0);
  Splat* splats = out.splats.get();
  int* tile_rect = out.tile_rect.get();
  std::vector<uint32_t>& touched = out.touched;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      if (g.opacities[i] < kMinAlpha) continue;
      const Eigen::Vector3d p = camera.Project(g.positions[i].cast<double>());
      // J Sigma J^T with Sigma = R S^2 R^T, computed as (J R S)(J R S)^T: the Gaussian's axes
      // scaled by its standard deviations, in pixels (a third of the multiplications).
      const Eigen::Matrix<float, 2, 3> footprint_axes =
          (jacobian * g.rotations[i].toRotationMatrix()) * g.scales[i].asDiagonal();
      const Eigen::Matrix2f raw = footprint_axes * footprint_axes.transpose();
      const Eigen::Matrix2f cov = raw + kLowPass * Eigen::Matrix2f::Identity();
      const float det = cov.determinant();
      if (!(det > 0)) continue;
      // Mip-Splatting's 2D filter: the low-pass spreads a tiny Gaussian's mass, so its opacity
      // shrinks by sqrt(det before / det after) and its coverage stays what it was.
      float opacity = g.opacities[i];
      if (options.splat_filter == SplatFilter::kAntialiased) {
        opacity *= std::sqrt(std::max(0.f, raw.determinant()) / det);
        if (opacity < kMinAlpha) continue;
      }
      // Footprint: the box of the ellipse where alpha can still reach 1/255, i.e. Mahalanobis
      // distance sqrt(2 ln(255 opacity)) (3.33 sigma when opaque, less when faint). The
      // reference bins a 3 sigma square of the larger eigenvalue into tiles and so keeps or
      // drops the tail beyond 3 sigma depending on the tile; this keeps exactly the pixels the
      // 1/255 cut-off keeps, and is far tighter for Gaussians seen edge-on.
      const float log_reach = std::log(opacity / kMinAlpha);  // >= 0
      const float reach = std::sqrt(2.f * log_reach);
      const float rx = reach * std::sqrt(cov(0, 0)), ry = reach * std::sqrt(cov(1, 1));
      const float x = float(p.x()), y = float(p.y());
      const int x0 = std::clamp(FloorIndex((x - rx) / kTile), 0, tiles_x);
      const int x1 = std::clamp(FloorIndex((x + rx) / kTile) + 1, 0, tiles_x);
      const int y0 = std::clamp(FloorIndex((y - ry) / kTile), 0, tiles_x);
      const int y1 = std::clamp(FloorIndex((y + ry) / kTile) + 1, 0, tiles_x);
      if (x0 >= x1 || y0 >= y1) continue;
      Splat& s = splats[i];
      s.x = x, s.y = y, s.depth = float(p.z());
      s.extent_x = rx, s.extent_y = ry;
      s.conic_a = cov(1, 1) / det, s.conic_b = -cov(0, 1) / det, s.conic_c = cov(0, 0) / det;
      s.opacity = opacity;
      s.min_power = -log_reach;
      const Eigen::Vector3f c = GaussianColor(g, i, view_dir);
      s.color[0] = std::min(c.x(), 1.f), s.color[1] = std::min(c.y(), 1.f), s.color[2] = std::min(c.z(), 1.f);
      s.label = g.labels.empty() ? unlabelled_label : g.labels[i];
      int* r = &tile_rect[i * 4];
      r[0] = x0, r[1] = y0, r[2] = x1, r[3] = y1;
      touched[i] = uint32_t((x1 - x0) * (y1 - y0));
    }
  });

  return out;
}

// Sorts `order` by `keys` (parallel arrays), stably: least significant byte first, four
// counting passes.
void RadixSortByKey(std::vector<uint32_t>& keys, std::vector<uint32_t>& order) {
  std::vector<uint32_t> keys_out(keys.size()), order_out(order.size());
  for (int shift = 0; shift < 32; shift += 8) {
    size_t start[257] = {0};
    for (const uint32_t k : keys) ++start[((k >> shift) & 255) + 1];
    for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
    for (size_t i = 0; i < keys.size(); ++i) {
      const size_t at = start[(keys[i] >> shift) & 255]++;
      keys_out[at] = keys[i];
      order_out[at] = order[i];
    }
    keys.swap(keys_out);
    order.swap(order_out);
  }
}

// The per-tile front-to-back lists: every drawn Gaussian once in (depth, index) order (a radix
// sort of their depths), dealt into the tiles its footprint touches, so each tile's range comes
// out in the order of one global sort of (tile, depth, index) keys without sorting any tile.
// `tile_begin[t]` .. `tile_begin[t + 1]` is tile t's range of Gaussian indices (no keys: the
// order is the key, and 4 bytes an entry instead of 16 halve the dealing's memory traffic).
std::vector<uint32_t> SortIntoTiles(const ProjectedSplats& projected, int tiles, std::vector<size_t>& tile_begin) {
  const size_t n = projected.count;
  const int tiles_x = projected.tiles_x;
  const int* tile_rect = projected.tile_rect.get();
  const std::vector<uint32_t>& touched = projected.touched;
  std::vector<uint32_t> order, depth_keys;
  order.reserve(n);
  depth_keys.reserve(n);
  tile_begin.assign(size_t(tiles) + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!touched[i]) continue;
    order.push_back(uint32_t(i));
    depth_keys.push_back(SortableDepth(projected.splats[i].depth));
    const int* r = &tile_rect[i * 4];
    for (int ty = r[1]; ty < r[3]; ++ty)
      for (int tx = r[0]; tx < r[2]; ++tx) ++tile_begin[size_t(ty * tiles_x + tx) + 1];
  }
  RadixSortByKey(depth_keys, order);
  for (int t = 0; t < tiles; ++t) tile_begin[t + 1] += tile_begin[t];
  std::vector<uint32_t> entries(tile_begin[tiles]);
  std::vector<size_t> next(tile_begin.begin(), tile_begin.end() - 1);
  for (size_t k = 0; k < order.size(); ++k) {
    // Depth order is random over the rectangles (8 MB for 500 k Gaussians): fetch ahead, or
    // the loop waits on a cache miss per Gaussian (it was 30 % of the sort).
    if (k + 16 < order.size()) __builtin_prefetch(&tile_rect[size_t(order[k + 16]) * 4]);
    const int* r = &tile_rect[size_t(order[k]) * 4];
    for (int ty = r[1]; ty < r[3]; ++ty)
      for (int tx = r[0]; tx < r[2]; ++tx) {
        entries[next[ty * tiles_x + tx]++] = order[k];
      }
  }
  return entries;
}

// The columns of a tile (bit i: pixel x_first + i) whose pixel centres lie within the splat's
// x extent: the per-pixel test |dx| <= extent_x, made once per splat and tile instead of on
// every row it reaches. The candidates are the extent's rounded bounds widened by one, which
// the test then settles exactly.
uint32_t ColumnsWithin(const Splat& s, int x_first, int width) {
  const int i0 = std::max(0, CeilIndex(s.x - s.extent_x - 0.5f) - x_first - 1);
  const int i1 = std::min(width - 1, FloorIndex(s.x + s.extent_x - 0.5f) - x_first + 1);
  uint32_t bits = 0;
  for (int i = i0; i <= i1; ++i)
    if (!(std::abs(s.x - (x_first + i + 0.5f)) > s.extent_x)) bits |= 1u << i;
  return bits;
}

// Blends the splats `row` lists (indices into `local` and `columns`, depth order) into one row
// of a tile's pixels, `pixels[i]` being pixel x_first + i. Bit i of `open` is set while pixel i
// is not yet opaque: a splat visits only the open pixels among its columns (most of a box's
// pixels are opaque already on a closed surface: they were 54 % of the visits of a per-pixel
// test).
void BlendRow(const std::vector<Splat>& local, const std::vector<uint32_t>& columns, const std::vector<uint32_t>& row,
              int x_first, float py, PixelBlend* pixels, uint32_t& open) {
  for (const uint32_t k : row) {
    const Splat& s = local[k];
    uint32_t visit = open & columns[k];
    const float dy = s.y - py;
    while (visit) {
      const int i = std::countr_zero(visit);
      visit &= visit - 1;
      const float dx = s.x - (x_first + i + 0.5f);
      const float power = -0.5f * (s.conic_a * dx * dx + s.conic_c * dy * dy) - s.conic_b * dx * dy;
      if (power > 0 || power < s.min_power) continue;
      const float alpha = std::min(kMaxAlpha, s.opacity * std::exp(power));
      if (alpha < kMinAlpha) continue;
      if (pixels[i].Add(s, alpha)) {
        open &= ~(1u << i);
        if (open == 0) return;
      }
    }
  }
}

// How many of a tile's entries are gathered at a time: the tile stops gathering once every
// pixel is opaque, so what lies behind a tile that turned opaque is never copied (30 % of the
// entries of bench-splat's views; most pixels of a surface of discs never reach the reference's
// 1e-4 transmittance, so the rest is blended in full).
constexpr size_t kGatherChunk = 64;

// Blends tile `tile` of the view front to back into `out` (the reference's per-pixel loop).
// The tile's Gaussians are taken in depth order, a chunk at a time: each chunk gathered
// (copied, so the blending reads them in order) and dealt to the rows its footprint box
// reaches, then each row not yet opaque blends the chunk splat by splat over the open pixels
// its box covers. Every pixel blends the same splats in the same order as a per-pixel loop, so
// the same sums; but a splat visits only its few pixels instead of every pixel of the tile
// testing it, and nothing is read once the tile is opaque.
void BlendTile(int tile, int size, const ProjectedSplats& projected, const std::vector<uint32_t>& entries,
               const std::vector<size_t>& tile_begin, ViewRender& out) {
  const int tiles_x = projected.tiles_x;
  const Splat* splats = projected.splats.get();
  const int tx = tile % tiles_x, ty = tile / tiles_x;
  const int y_first = ty * kTile, y_end = std::min(size, (ty + 1) * kTile), height = y_end - y_first;
  const int x_first = tx * kTile, x_end = std::min(size, (tx + 1) * kTile), width = x_end - x_first;
  // Per thread, reused tile after tile (their allocations were a tenth of the blending).
  thread_local std::vector<Splat> local;
  thread_local std::vector<uint32_t> columns;  // per local splat, ColumnsWithin
  thread_local std::vector<std::vector<uint32_t>> rows(kTile);
  thread_local PixelBlend blend[kTile][kTile];
  static_assert(kTile <= 31, "a row's open pixels are the bits of a uint32_t");
  uint32_t open[kTile];  // per row, bit i set while pixel i is not yet opaque
  for (int r = 0; r < height; ++r) {
    open[r] = (1u << width) - 1;
    for (int i = 0; i < width; ++i) blend[r][i].Clear();
  }
  int open_rows = height;
  const size_t begin = tile_begin[tile], end = tile_begin[tile + 1];
  for (size_t chunk = begin; chunk < end && open_rows > 0; chunk += kGatherChunk) {
    const size_t chunk_end = std::min(end, chunk + kGatherChunk);
    local.clear();
    columns.clear();
    for (auto& row : rows) row.clear();
    for (size_t k = chunk; k < chunk_end; ++k) {
      // Depth order is memory-random over the splats (tens of MB): fetch a few entries ahead,
      // or every gather waits on a cache miss (it was most of the blending time).
      if (k + 16 < end) __builtin_prefetch(&splats[entries[k + 16]]);
      const Splat& s = splats[entries[k]];
      const uint32_t within = ColumnsWithin(s, x_first, width);
      if (!within) continue;  // no pixel centre of the tile within its x extent
      const int r0 = std::max(y_first, CeilIndex(s.y - s.extent_y - 0.5f));
      const int r1 = std::min(y_end - 1, FloorIndex(s.y + s.extent_y - 0.5f));
      bool kept = false;
      for (int r = r0; r <= r1; ++r)
        if (open[r - y_first] > 0) rows[r - y_first].push_back(uint32_t(local.size())), kept = true;
      if (kept) local.push_back(s), columns.push_back(within);
    }
    for (int r = 0; r < height; ++r) {
      if (open[r] == 0 || rows[r].empty()) continue;
      BlendRow(local, columns, rows[r], x_first, y_first + r + 0.5f, blend[r], open[r]);
      if (open[r] == 0) --open_rows;
    }
  }
  for (int r = 0; r < height; ++r)
    for (int i = 0; i < width; ++i) blend[r][i].Write(x_first + i, y_first + r, out);
}

}  // namespace

// Splats every Gaussian into the view: project, sort into tiles, blend each tile (in parallel).
ViewRender SplatView(const GaussianCloud& g, const Camera& camera, const RenderOptions& options, SplatStats* stats,
                     uint16_t unlabelled_label) {
  options.Check();
  const int size = camera.size();
  const int tiles_x = (size + kTile - 1) / kTile, tiles = tiles_x * tiles_x;
  const ProjectedSplats projected = ProjectSplats(g, camera, options, unlabelled_label);
  std::vector<size_t> tile_begin;
  const std::vector<uint32_t> entries = SortIntoTiles(projected, tiles, tile_begin);
  ViewRender out;
  out.view = camera.view();
  out.rgba = cv::Mat(size, size, CV_8UC4, cv::Scalar::all(0));
  out.labels = cv::Mat(size, size, CV_16U, cv::Scalar(0));
  out.depth = cv::Mat(size, size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  out.supersample = 1;
  tbb::parallel_for(0, tiles, [&](int tile) { BlendTile(tile, size, projected, entries, tile_begin, out); });
  if (options.keep_samples) out.sample_labels = out.labels.clone();
  if (stats) {
    stats->tile_entries = entries.size();
    stats->visible = size_t(std::count_if(projected.touched.begin(), projected.touched.end(), [](uint32_t t) { return t > 0; }));
  }
  return out;
}

}  // namespace svg360
