#include "svg360/render/resolve.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#define SVG360_AVX2_KERNEL 1
#include <immintrin.h>
#endif

namespace svg360::raster {

namespace {

// Adds sample (sx, sy) of the tile to `sum`; returns the part id it shows (0 = none).
int AddSample(const TileLayers& layers, const SurfaceReader& reader, int sx, int sy, PixelSum& sum) {
  const cv::Rect& rect = layers.opaque.rect;
  const size_t idx = size_t(sy - rect.y) * rect.width + (sx - rect.x);
  const int fo = layers.opaque.face[idx], fc = layers.any_clear ? layers.clear.face[idx] : -1;
  if (fo < 0 && fc < 0) return 0;
  if (fo < 0) {  // see-through over background: straight colour, coverage carries the opacity
    const TexelRead t = reader.Read(fc, sx, sy);
    const float a = reader.TexelOpacity(fc, t);
    if (a > 0) sum.Vote(t.label, 1);  // a texel showing nothing (a glow's clear rim, or taken away) has no say
    sum.min_depth = std::min(sum.min_depth, layers.clear.depth[idx]);
    sum.color += t.color * a;
    sum.coverage += a;
    return a > 0 ? t.label : 0;  // the part is there however faint: it is traced, drawn with its opacity
  }
  const TexelRead r = reader.Read(fo, sx, sy);
  cv::Vec3f color = r.color;
  int label = r.label;
  sum.min_depth = std::min(sum.min_depth, layers.opaque.depth[idx]);
  if (fc >= 0) {
    const TexelRead t = reader.Read(fc, sx, sy);
    const float a = reader.TexelOpacity(fc, t);
    color = t.color * a + color * (1 - a);
    if (a > 0.5f || (a > 0 && reader.Fades(fc))) label = t.label;  // a glow wherever it shows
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

}  // namespace

void ResolveRawTile(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, ViewRender& out) {
  if (out.sample_labels.depth() == CV_8U) ResolveRawTileAs<uint8_t>(layers, reader, ss, keep_samples, out);
  else ResolveRawTileAs<uint16_t>(layers, reader, ss, keep_samples, out);
}

void ResolveTile(const TileLayers& layers, const SurfaceReader& reader, int ss, bool keep_samples, PixelSum& sum,
                 ViewRender& out) {
  const cv::Rect rect = layers.opaque.rect;
  for (int y = rect.y / ss; y < (rect.y + rect.height) / ss; ++y)
    for (int x = rect.x / ss; x < (rect.x + rect.width) / ss; ++x) ResolvePixel(layers, reader, x, y, ss, keep_samples, sum, out);
}

}  // namespace svg360::raster
