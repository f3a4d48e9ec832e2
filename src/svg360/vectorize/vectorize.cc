#include "svg360/vectorize/vectorize.h"
#include "svg360/vectorize/vectorize_internal.h"
#include "svg360/vectorize/gradient_fill.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/lift/asset.h"
#include "svg360/util/error.h"

namespace svg360 {

using vectorize_internal::Cluster;
using vectorize_internal::ClusterPartColors;
using vectorize_internal::BillboardGradientInView;
using vectorize_internal::GradientInView;
using vectorize_internal::ImageInView;
using vectorize_internal::PartColors;

namespace {

double LabDistanceSquared(const Lab& a, const Lab& b) {
  return (a.L - b.L) * (a.L - b.L) + (a.a - b.a) * (a.a - b.a) + (a.b - b.b) * (a.b - b.b);
}

// Deterministic weighted k-means in CIELAB over distinct colours: farthest-point start, ten
// Lloyd iterations.
std::vector<Cluster> KMeans(const std::vector<Lab>& colors, const std::vector<double>& weights, int k) {
  std::vector<Cluster> centers;
  CheckInvariant(!colors.empty() && colors.size() == weights.size(), "KMeans needs colours");
  const size_t heaviest = std::max_element(weights.begin(), weights.end()) - weights.begin();
  centers.push_back({colors[heaviest], 0});
  while (int(centers.size()) < k) {
    double best = -1;
    size_t pick = 0;
    for (size_t i = 0; i < colors.size(); ++i) {
      double nearest = 1e300;
      for (const Cluster& c : centers) nearest = std::min(nearest, LabDistanceSquared(colors[i], c.center));
      if (nearest * weights[i] > best) {
        best = nearest * weights[i];
        pick = i;
      }
    }
    if (best <= 0) break;
    centers.push_back({colors[pick], 0});
  }
  std::vector<int> assign(colors.size(), 0);
  for (int iteration = 0; iteration < 10; ++iteration) {
    for (size_t i = 0; i < colors.size(); ++i) {
      double best = 1e300;
      for (size_t c = 0; c < centers.size(); ++c) {
        const double d = LabDistanceSquared(colors[i], centers[c].center);
        if (d < best) {
          best = d;
          assign[i] = int(c);
        }
      }
    }
    std::vector<Lab> sum(centers.size());
    std::vector<double> w(centers.size(), 0);
    for (size_t i = 0; i < colors.size(); ++i) {
      Lab& s = sum[assign[i]];
      s.L += colors[i].L * weights[i];
      s.a += colors[i].a * weights[i];
      s.b += colors[i].b * weights[i];
      w[assign[i]] += weights[i];
    }
    for (size_t c = 0; c < centers.size(); ++c) {
      if (w[c] > 0) centers[c].center = {sum[c].L / w[c], sum[c].a / w[c], sum[c].b / w[c]};
      centers[c].weight = w[c];
    }
  }
  return centers;
}

int Nearest(const std::vector<Cluster>& centers, const Lab& lab) {
  int best = 0;
  double d = 1e300;
  for (size_t c = 0; c < centers.size(); ++c) {
    const double e = LabDistanceSquared(lab, centers[c].center);
    if (e < d) {
      d = e;
      best = int(c);
    }
  }
  return best;
}

uint32_t Pack(const cv::Vec4b& p) { return (uint32_t(p[0]) << 16) | (uint32_t(p[1]) << 8) | p[2]; }
Rgb Unpack(uint32_t v) { return {uint8_t(v >> 16), uint8_t((v >> 8) & 255), uint8_t(v & 255)}; }

}  // namespace

void VectorizeOptions::Check() const {
  trace.Check();
  CheckOption(max_layers >= 1 && max_layers <= 16, "--max-layers", "must be 1 to 16");
  CheckOption(layer_delta_e > 0 && layer_delta_e <= 100, "--layer-delta-e", "must be in (0, 100]");
  CheckOption(gradient_max_layers >= 1 && gradient_max_layers <= 16, "--gradient-max-layers", "must be 1 to 16");
  CheckOption(image_fit_px > 0 && image_fit_px <= 100, "--image-fit-px", "must be in (0, 100]");
  CheckOption(gradient_fit_delta_e > 0 && gradient_fit_delta_e <= 100, "--gradient-fit-delta-e", "must be in (0, 100]");
  CheckOption(gradient_layer_delta_e > 0 && gradient_layer_delta_e <= 100, "--gradient-layer-delta-e",
              "must be in (0, 100]");
  CheckOption(overlap_px >= 0 && overlap_px <= 16, "--overlap-px", "must be 0 to 16");
  CheckInvariant(std::isfinite(frame.origin_x) && std::isfinite(frame.origin_y) && frame.units_per_pixel > 0 &&
                     std::isfinite(frame.units_per_pixel),
                 "VectorizeOptions: bad path frame");
}

int VectorView::PathCount() const {
  int n = 0;
  for (const PartVector& p : parts) n += static_cast<int>(p.layers.size() + p.strokes.size());
  return n;
}

std::vector<int> PartOrder(const ViewRender& view) {
  const cv::Mat& labels = view.labels;
  const cv::Mat& depth = view.depth;
  const float tolerance = 3.0f / view.rgba.cols;  // object units: a few pixels of surface slope
  std::vector<uint8_t> seen(size_t(std::numeric_limits<uint16_t>::max()) + 1, 0);
  std::map<std::pair<int, int>, std::pair<double, int>> boundary;  // (a<b) -> sum(depth_a - depth_b), count
  std::pair<int, int> last_pair{-1, -1};
  std::pair<double, int>* last_entry = nullptr;  // runs of boundary pixels share a pair
  // Pixel (x, y) of part a against its neighbour (nx, ny) of part b.
  const auto add = [&](int a, int b, int x, int y, int nx, int ny) {
    // Views without depth (a folder of renders) order parts by paint order alone.
    double diff = depth.empty() ? 0.0 : double(depth.at<float>(y, x)) - depth.at<float>(ny, nx);
    if (!std::isfinite(diff)) diff = 0;
    const std::pair<int, int> pair{std::min(a, b), std::max(a, b)};
    if (pair != last_pair) {
      last_pair = pair;
      last_entry = &boundary[pair];
    }
    last_entry->first += a < b ? diff : -diff;
    last_entry->second += 1;
  };
  const auto four = [](const uint16_t* p) {
    uint64_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  for (int y = 0; y < labels.rows; ++y) {
    const uint16_t* row = labels.ptr<uint16_t>(y);
    const uint16_t* below = y + 1 < labels.rows ? labels.ptr<uint16_t>(y + 1) : nullptr;
    for (int x = 0; x < labels.cols; ++x) {
      // Four pixels at once inside a part or the background: when they, their right neighbours
      // and the pixels below all hold one label, none of them is on a boundary (most pixels;
      // the per-pixel tests were 1.4 % of a run).
      if (below && x + 4 < labels.cols && four(row + x) == four(row + x + 1) && four(row + x) == four(below + x)) {
        seen[row[x]] = 1;  // seen[0] is never read
        x += 3;
        continue;
      }
      const int a = row[x];
      if (a == 0) continue;
      seen[size_t(a)] = 1;
      if (x + 1 < labels.cols && row[x + 1] != 0 && row[x + 1] != a) add(a, row[x + 1], x, y, x + 1, y);
      if (below && below[x] != 0 && below[x] != a) add(a, below[x], x, y, x, y + 1);
    }
  }
  std::vector<int> present;  // ascending
  for (size_t a = 1; a < seen.size(); ++a)
    if (seen[a]) present.push_back(int(a));
  // Edges behind -> front.
  std::map<int, std::vector<int>> front_of;
  std::map<int, int> indegree;
  for (int p : present) indegree[p] = 0;
  for (const auto& [pair, stat] : boundary) {
    const double mean = stat.first / stat.second;  // depth(low label) - depth(high label)
    int behind = pair.first, front = pair.second;  // same surface: later paint in front
    if (mean < -tolerance) std::swap(behind, front);  // the low label is closer
    front_of[behind].push_back(front);
    indegree[front]++;
  }
  std::vector<int> order;
  std::set<int> ready, done;
  for (const auto& [p, d] : indegree)
    if (d == 0) ready.insert(p);
  while (order.size() < present.size()) {
    int next;
    if (!ready.empty()) {
      next = *ready.begin();
      ready.erase(ready.begin());
    } else {  // a cycle: take the earliest-painted part left
      next = *std::find_if(present.begin(), present.end(), [&](int p) { return !done.count(p); });
    }
    if (done.count(next)) continue;
    done.insert(next);
    order.push_back(next);
    for (int f : front_of[next]) {
      if (--indegree[f] == 0 && !done.count(f)) ready.insert(f);
    }
  }
  return order;
}

namespace {

// Where each part shows in a view: its solid pixels (coverage >= 0.5) counted and boxed in one
// pass, so every later step works on the part's box instead of the whole view.
struct PartExtent {
  int64_t count = 0;
  int x0 = std::numeric_limits<int>::max(), y0 = std::numeric_limits<int>::max(), x1 = -1, y1 = -1;
  cv::Rect Box() const { return count ? cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1) : cv::Rect(); }
};

// The box a part is vectorized in: its extent with room for the overlap under the parts in
// front and potrace's border, inside the view.
cv::Rect PartBox(const PartExtent& extent, const cv::Rect& frame, const VectorizeOptions& options) {
  const int margin = options.overlap_px + 2;
  return (extent.Box() - cv::Point(margin, margin) + cv::Size(2 * margin, 2 * margin)) & frame;
}

// Per part, its solid pixels' count and bounding box. A row is walked run by run (a run: equal
// labels over solid pixels), each run counted and boxed once: per pixel, only the comparisons
// that end runs (the per-pixel updates were 3 % of a run).
std::vector<PartExtent> VisibleExtents(const cv::Mat& labels, const cv::Mat& solid, size_t parts) {
  std::vector<PartExtent> extents(parts + 1);
  for (int y = 0; y < labels.rows; ++y) {
    const uint16_t* label = labels.ptr<uint16_t>(y);
    const uint8_t* in = solid.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols;) {
      if (!in[x]) {
        ++x;
        continue;
      }
      const uint16_t l = label[x];
      const int begin = x;
      while (x < labels.cols && in[x] && label[x] == l) ++x;
      if (l == 0 || l > parts) continue;
      PartExtent& e = extents[l];
      e.count += x - begin;
      e.x0 = std::min(e.x0, begin);
      e.x1 = std::max(e.x1, x - 1);
      e.y0 = std::min(e.y0, y);
      e.y1 = std::max(e.y1, y);
    }
  }
  return extents;
}

}  // namespace

namespace vectorize_internal {

PartColors ClusterPartColors(const ViewRender& view, const Part& part, bool gradient, const cv::Mat& visible,
                             const cv::Rect& box, int64_t count, const VectorizeOptions& options) {
  PartColors out;
  out.layer_of = cv::Mat(box.size(), CV_8U, cv::Scalar(255));
  // A flat fill is its own colour; a fill with a stroke around it shows two (issue 40 §2):
  // those are clustered from the render like any other.
  if (options.trust_part_colors && part.fill.kind == Paint::Kind::kColor && !part.stroke && !part.color_measured) {
    out.clusters.push_back({ToLab(part.color), double(count)});
    out.layer_of.setTo(0, visible);
    return out;
  }
  cv::Mat interior;
  cv::erode(visible, interior, cv::Mat(), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  if (cv::countNonZero(interior) == 0 || cv::countNonZero(interior) < count / 4) interior = visible;
  const cv::Mat rgba = view.rgba(box);
  std::map<uint32_t, double> histogram;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      if (interior.at<uint8_t>(y, x)) histogram[Pack(rgba.at<cv::Vec4b>(y, x))] += 1;
  std::vector<Rgb> rgb;
  std::vector<double> weights;
  for (const auto& [packed, w] : histogram) {
    rgb.push_back(Unpack(packed));
    weights.push_back(w);
  }
  const std::vector<Lab> lab = ToLab(rgb);
  // A gradient is a ramp: finer layers, or its front view shows bands.
  const int max_layers = gradient ? std::max(options.max_layers, options.gradient_max_layers) : options.max_layers;
  const double layer_delta_e = gradient ? std::min(options.layer_delta_e, options.gradient_layer_delta_e) : options.layer_delta_e;
  std::vector<Cluster> clusters;
  for (int k = 1; k <= max_layers; ++k) {
    clusters = KMeans(lab, weights, k);
    double within = 0, total = 0;
    for (size_t i = 0; i < lab.size(); ++i) {
      total += weights[i];
      if (DeltaE2000(lab[i], clusters[Nearest(clusters, lab[i])].center) <= layer_delta_e) within += weights[i];
    }
    if (within >= 0.98 * total || int(clusters.size()) < k) break;
  }
  std::vector<int> rank(clusters.size());
  for (size_t c = 0; c < rank.size(); ++c) rank[c] = int(c);
  std::stable_sort(rank.begin(), rank.end(), [&](int a, int b) { return clusters[a].weight > clusters[b].weight; });
  for (int r : rank) out.clusters.push_back(clusters[r]);
  std::map<uint32_t, int> lookup;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      if (!visible.at<uint8_t>(y, x)) continue;
      const uint32_t packed = Pack(rgba.at<cv::Vec4b>(y, x));
      auto found = lookup.find(packed);
      if (found == lookup.end()) found = lookup.emplace(packed, Nearest(out.clusters, ToLab(Unpack(packed)))).first;
      out.layer_of.at<uint8_t>(y, x) = uint8_t(found->second);
    }
  return out;
}

}  // namespace vectorize_internal

namespace {

// Eight mask bytes at once, as one word: zero when all are; ZeroBytes says which are (SWAR).
inline uint64_t Word(const uint8_t* bytes) {
  uint64_t v;
  std::memcpy(&v, bytes, sizeof v);
  return v;
}
// Per byte of v, its top bit where the byte is zero (no carries cross bytes).
inline uint64_t ZeroBytes(uint64_t v) {
  constexpr uint64_t kLow7 = 0x7F7F7F7F7F7F7F7FULL, kHigh = 0x8080808080808080ULL;
  return ~(((v & kLow7) + kLow7) | v) & kHigh;
}

// The runs of set (non-zero) pixels of a mask row over columns [lo, hi), as [begin, end)
// relative to column `origin`: 32 bytes a step through zeros (the eight-byte skip was 13 % of
// the dilation's samples), eight through ones, and where a run starts or ends inside a word,
// its byte found from the word's bits (countr_zero: the rows are little-endian words) rather
// than byte by byte.
void RowRuns(const uint8_t* row, int lo, int hi, int origin, std::vector<std::pair<int, int>>& runs) {
  static_assert(std::endian::native == std::endian::little, "RowRuns reads bytes as little-endian words");
  runs.clear();
  for (int x = lo; x < hi;) {
    while (x + 32 <= hi && (Word(row + x) | Word(row + x + 8) | Word(row + x + 16) | Word(row + x + 24)) == 0) x += 32;
    bool found = false;
    for (; x + 8 <= hi; x += 8)
      if (const uint64_t v = Word(row + x)) {
        x += std::countr_zero(v) / 8;
        found = true;
        break;
      }
    if (!found) {
      while (x < hi && !row[x]) ++x;
      if (x >= hi) break;
    }
    const int begin = x;
    bool ended = false;
    for (; x + 8 <= hi; x += 8)
      if (const uint64_t zeros = ZeroBytes(Word(row + x))) {
        x += std::countr_zero(zeros) / 8;
        ended = true;
        break;
      }
    if (!ended)
      while (x < hi && row[x]) ++x;
    runs.push_back({begin - origin, x - origin});
  }
}

// The bounding box of a mask's set bytes, gathered row by row (each row's first and last set
// byte, eight bytes a step over zeros) while the rows are still in cache: cv::boundingRect
// made another pass over every mask.
struct MaskBox {
  int x0 = std::numeric_limits<int>::max(), y0 = std::numeric_limits<int>::max(), x1 = -1, y1 = -1;
  // Adds the set bytes of row[lo, hi), which is row y of the mask.
  void AddRow(const uint8_t* row, int lo, int hi, int y) {
    int first = lo;
    while (first + 8 <= hi && Word(row + first) == 0) first += 8;
    while (first < hi && !row[first]) ++first;
    if (first >= hi) return;
    int end = hi;
    while (end - 8 >= first && Word(row + end - 8) == 0) end -= 8;
    while (!row[end - 1]) --end;
    x0 = std::min(x0, first);
    x1 = std::max(x1, end - 1);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  void Add(const cv::Rect& r) {
    if (r.empty()) return;
    x0 = std::min(x0, r.x), y0 = std::min(y0, r.y);
    x1 = std::max(x1, r.x + r.width - 1), y1 = std::max(y1, r.y + r.height - 1);
  }
  cv::Rect Rect() const { return x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1); }
};

// Row kernels, vectorized by the compiler: separate functions with __restrict rows and a
// plain count (inline, the loops stayed scalar: a uint8_t store may alias the bounds). Integer
// work, so the AVX2 clone (chosen at load time where the CPU has it) gives the same bytes;
// EqualsRow reads a part's box of per-sample ids, 3 % of a run at SSE2 width.
__attribute__((target_clones("avx2", "default"))) void EqualsRow(const uint16_t* __restrict in,
                                                                 uint8_t* __restrict out, int n, uint16_t value) {
  for (int x = 0; x < n; ++x) out[x] = in[x] == value ? 255 : 0;
}
__attribute__((target_clones("avx2", "default"))) void EqualsRow(const uint8_t* __restrict in,
                                                                 uint8_t* __restrict out, int n, uint8_t value) {
  for (int x = 0; x < n; ++x) out[x] = in[x] == value ? 255 : 0;
}
__attribute__((target_clones("avx2", "default"))) void OrRow(uint8_t* __restrict to, const uint8_t* __restrict from,
                                                             int n) {
  for (int x = 0; x < n; ++x) to[x] |= from[x];
}

// A part's shape at tracing resolution: 255 where `labels` (CV_8U or CV_16U, see
// ViewRender::sample_labels) is `label`, with its bounding box (one pass instead of
// cv::compare and a cv::boundingRect).
cv::Mat PartShape(const cv::Mat& labels, uint16_t label, cv::Rect& box) {
  CheckInvariant(labels.type() == CV_8U || labels.type() == CV_16U, "PartShape: sample ids are CV_8U or CV_16U");
  cv::Mat shape(labels.size(), CV_8U);
  const bool bytes = labels.type() == CV_8U;
  MaskBox extent;
  for (int y = 0; y < labels.rows; ++y) {
    uint8_t* out = shape.ptr<uint8_t>(y);
    if (!bytes) EqualsRow(labels.ptr<uint16_t>(y), out, labels.cols, label);
    else if (label <= 255) EqualsRow(labels.ptr<uint8_t>(y), out, labels.cols, uint8_t(label));
    else std::memset(out, 0, size_t(labels.cols));  // no byte holds this id
    extent.AddRow(out, 0, labels.cols, y);
  }
  box = extent.Rect();
  return shape;
}

// The bottom layer: the whole part, extended under the parts in front of it (paper §3.4's
// overlap, so no background shows through seams), in place on `mask` (the part's shape, whose
// set bytes lie in `shape_box`): the shape dilated by `radius`, ANDed with `front_mask`, added
// (GrowUnder). Dilated only over `front`, a rectangle holding every set byte of `front_mask` (the
// dilation is the costliest step of a part; outside the front parts the AND adds nothing, so any
// such rectangle gives the same mask). `tight` receives the mask's bounding box.
void ExtendUnderFront(cv::Mat& mask, const cv::Rect& shape_box, const cv::Mat& front_mask, const cv::Rect& front,
                      int radius, cv::Rect& tight) {
  MaskBox extent;
  extent.Add(shape_box);
  if (front.area() > 0) {
    GrowUnder(mask, front_mask, front, radius);
    for (int y = front.y; y < front.y + front.height; ++y) extent.AddRow(mask.ptr<uint8_t>(y), front.x, front.x + front.width, y);
  }
  tight = extent.Rect();
}

// Run-length: a source row's run [a, b) dilated by reach L is [a - L, b + L), so an output row is
// the union of its disc rows' widened runs, merged once (cv::dilate made a pass per disc point,
// a byte-wise version 26 passes per row at radius 6). Calls emit(y, begin, end) for each merged
// span of output row y of `rect` (inside the mask), begin and end relative to rect.x, rows in
// ascending order. Every mask row that output row y reads is read before emit is called for
// row y, and row y itself no later: emit may write row y of `mask` (GrowUnder).
template <class Emit>
void ForEachDilatedSpan(const cv::Mat& mask, const cv::Rect& rect, int radius, Emit&& emit) {
  // The disc's rows: row j (offset j - radius) reaches reach[j] columns either side (-1: none).
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1});
  const int rows = 2 * radius + 1;
  std::vector<int> reach(size_t(rows), -1);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < rows; ++i)
      if (disc.at<uint8_t>(j, i)) reach[size_t(j)] = std::max(reach[size_t(j)], std::abs(i - radius));
  // The disc's rows from the middle outwards, reach never growing: the widened runs of an edge
  // then come nearly sorted (their begins a - reach rise), which the sort's insertion pass
  // takes in one sweep; in row order they fell and rose again (a quarter of the dilation was
  // the sort). The sorted spans are the same.
  std::vector<int> widest_first{radius};
  for (int d = 1; d <= radius; ++d) widest_first.insert(widest_first.end(), {radius - d, radius + d});
  // Per mask row (a ring of the last `rows` rows) its runs over the columns that reach rect.
  const int width = rect.width;
  const int lo = std::max(0, rect.x - radius), hi = std::min(mask.cols, rect.x + width + radius);
  std::vector<std::vector<std::pair<int, int>>> ring(static_cast<size_t>(rows));
  // Widened runs as begin << 32 | end (begin >= 0), sorted as plain integers in the order
  // std::pair's would give, without its slower three-way comparison.
  std::vector<uint64_t> spans;
  const int y0 = std::max(0, rect.y - radius), y1 = std::min(mask.rows, rect.y + rect.height + radius);
  int next = y0;  // the first mask row whose runs are not in the ring yet
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    for (; next < std::min(y1, y + radius + 1); ++next) RowRuns(mask.ptr<uint8_t>(next), lo, hi, rect.x, ring[size_t(next % rows)]);
    spans.clear();
    for (const int j : widest_first) {
      const int from = y + j - radius, r = reach[size_t(j)];
      if (r < 0 || from < y0 || from >= y1) continue;
      for (const auto& [a, b] : ring[size_t(from % rows)]) {
        const int begin = std::max(0, a - r), end = std::min(width, b + r);
        if (begin < end) spans.push_back(uint64_t(begin) << 32 | uint64_t(end));
      }
    }
    if (spans.empty()) continue;
    std::sort(spans.begin(), spans.end());
    const auto first_of = [](uint64_t span) { return int(span >> 32); };
    const auto second_of = [](uint64_t span) { return int(span & 0xffffffffu); };
    int begin = first_of(spans[0]), end = second_of(spans[0]);
    for (const uint64_t span : spans) {
      const int a = first_of(span), b = second_of(span);
      if (a > end) {
        emit(y, begin, end);
        begin = a;
      }
      end = std::max(end, b);
    }
    emit(y, begin, end);
  }
}

}  // namespace

cv::Mat DilateByDisc(const cv::Mat& mask, const cv::Rect& where, int radius) {
  CheckInvariant(mask.type() == CV_8UC1 && radius >= 0, "DilateByDisc: a CV_8U mask and a radius >= 0");
  const cv::Rect rect = where & cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat out(where.size(), CV_8U, cv::Scalar(0));
  if (rect.empty()) return out;
  ForEachDilatedSpan(mask, rect, radius, [&](int y, int begin, int end) {
    std::memset(out.ptr<uint8_t>(y - where.y) + (rect.x - where.x) + begin, 255, size_t(end - begin));
  });
  return out;
}

void GrowUnder(cv::Mat& mask, const cv::Mat& within, const cv::Rect& where, int radius) {
  CheckInvariant(mask.type() == CV_8UC1 && within.type() == CV_8UC1 && within.size() == mask.size() && radius >= 0,
                 "GrowUnder: CV_8U mask and bound of one size, a radius >= 0");
  const cv::Rect rect = where & cv::Rect(0, 0, mask.cols, mask.rows);
  if (rect.empty()) return;
  // In place: ForEachDilatedSpan has read every row that row y's spans come from before it
  // hands them over, so the rows it writes are never read again.
  ForEachDilatedSpan(mask, rect, radius, [&](int y, int begin, int end) {
    const int x = rect.x + begin;
    OrRow(mask.ptr<uint8_t>(y) + x, within.ptr<uint8_t>(y) + x, end - begin);
  });
}

namespace {

// What every part of one view is traced against: the view, its solid pixels, the tracing
// resolution, and the union of the parts in front of the current one (at tracing resolution,
// built from the front), with a rectangle holding all of its set bytes.
struct ViewTracing {
  explicit ViewTracing(const ViewRender& v) : view(v) {}
  const ViewRender& view;
  // The part ids the parts' shapes are traced from, per pixel and per sample: the view's own,
  // except that with see-through decals a part that is not one of them takes its under-labels
  // (it is traced whole under them; issue 40 §3).
  cv::Mat opaque_labels, opaque_samples;
  std::vector<uint8_t> see_through;  // per label: IsSeeThrough
  // Per label: it shows in opaque_labels (a see-through part under another one: a translucent
  // body under a sheen), so it is traced whole from them too.
  std::vector<uint8_t> in_opaque;
  cv::Mat solid;       // CV_8U, coverage >= 0.5
  bool hires = false;  // tracing the renderer's per-sample part ids
  int ss = 1;          // samples per pixel side of the tracing resolution
  cv::Mat in_front;         // over `in_front_box` only: no part's box reaches beyond it
  cv::Rect in_front_box;    // at tracing resolution
  cv::Rect in_front_area;   // the union of the traced shapes' boxes
};

// The mask of colour layer r > 0 of a part: its shape where the pixel's cluster is r or above.
// Under a see-through decal a part's colour layers (a gradient's bands) go on as they are next
// to it: each pixel of `traced` without a layer takes the nearest pixel's layer.
void ContinueLayersUnder(cv::Mat& layer_of, const cv::Mat& traced) {
  const cv::Mat assigned = layer_of != 255;
  if (cv::countNonZero(assigned) == 0) return;
  cv::Mat distance, nearest;
  cv::distanceTransform(~assigned, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<uint8_t> layer_at(1, 255);  // by distanceTransform's pixel label, 1-based in scan order
  for (int y = 0; y < layer_of.rows; ++y)
    for (int x = 0; x < layer_of.cols; ++x)
      if (assigned.at<uint8_t>(y, x)) layer_at.push_back(layer_of.at<uint8_t>(y, x));
  for (int y = 0; y < layer_of.rows; ++y)
    for (int x = 0; x < layer_of.cols; ++x) {
      if (!traced.at<uint8_t>(y, x) || assigned.at<uint8_t>(y, x)) continue;
      const int k = nearest.at<int>(y, x);
      if (k > 0 && size_t(k) < layer_at.size()) layer_of.at<uint8_t>(y, x) = layer_at[size_t(k)];
    }
}

cv::Mat UpperLayerMask(const cv::Mat& shape, const cv::Mat& layer_of_hi, size_t r) {
  return shape & (layer_of_hi >= uint8_t(r)) & (layer_of_hi != 255);
}

// A part drawn as one layer of `color` over its visible pixels (a part drawn with a gradient).
PartColors OneLayer(Rgb color, const cv::Mat& visible, const cv::Rect& box, int64_t count) {
  PartColors out;
  out.layer_of = cv::Mat(box.size(), CV_8U, cv::Scalar(255));
  out.layer_of.setTo(0, visible);
  out.clusters.push_back({ToLab(color), double(count)});
  return out;
}

// A part that fades (a glow) whose gradient cannot be mapped into the view (seen edge-on): its
// colour bands as any part's, where the view is at least half opaque, not wherever it paints
// (its faint rim over nothing would trace to specks). False where it shows nowhere so.
bool KeepFadingCore(const ViewRender& view, const cv::Rect& box, cv::Mat& traced, cv::Mat& visible, cv::Mat& shape,
                    cv::Rect& shape_box) {
  cv::Mat alpha;
  cv::extractChannel(view.rgba(box), alpha, 3);
  const cv::Mat core = alpha >= 128;
  traced &= core;
  visible &= core;
  if (shape.size() == core.size()) {
    shape &= core;
  } else {  // the tracing resolution's shape
    cv::Mat core_hi;
    cv::resize(core, core_hi, shape.size(), 0, 0, cv::INTER_NEAREST);
    shape &= core_hi;
  }
  shape_box = cv::boundingRect(shape);
  return cv::countNonZero(visible) > 0 && !shape_box.empty();
}

// A glow drawn with its gradient: pinholes in its shape (its faint rim's texels seen face-on
// from the side show no alpha) closed, a pixel wide (`ss` samples a pixel), so that its path
// is one outline, not a hairline of specks.
void CloseFadingPinholes(cv::Mat& shape, int ss) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * ss + 1, 2 * ss + 1));
  cv::morphologyEx(shape, shape, cv::MORPH_CLOSE, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
}

// One visible part (paper §3.4): its colour layers, the bottom one whole and extended under the
// parts in front, each traced to paths; then the part joins the ones in front.
PartVector VectorizePart(ViewTracing& t, const Part& info, int label, const PartExtent& extent,
                         const VectorizeOptions& options) {
  const ViewRender& view = t.view;
  const int ss = t.ss;
  PartVector part;
  part.label = label;
  part.opacity = info.opacity;
  part.visible_pixels = extent.count;
  part.gradient = info.fill.kind == Paint::Kind::kGradient;
  const cv::Rect frame(0, 0, view.labels.cols, view.labels.rows);
  const cv::Rect box = PartBox(extent, frame, options);
  const cv::Rect box_hi(box.x * ss, box.y * ss, box.width * ss, box.height * ss);
  // Traced from the view's own ids: a see-through part not under another one.
  const bool own = t.opaque_labels.empty() || (t.see_through[label] && !t.in_opaque[label]);
  const cv::Mat& labels = own ? view.labels : t.opaque_labels;
  cv::Mat traced = (labels(box) == label) & t.solid(box);
  cv::Rect shape_box;  // in box_hi
  cv::Mat shape = t.hires ? PartShape((own ? view.sample_labels : t.opaque_samples)(box_hi), uint16_t(label), shape_box) : traced;
  if (!t.hires) shape_box = cv::boundingRect(traced);
  // Colours from where the part itself shows (all of its shape when a see-through decal covers it).
  cv::Mat visible = own ? traced : (view.labels(box) == label) & t.solid(box);
  if (!own && cv::countNonZero(visible) == 0) visible = traced;
  // A gradient with translucent stops shows what lies under it: drawn as a gradient only where
  // that is drawn whole beneath it (a see-through part); otherwise its bands are the composite.
  // A glow is drawn with its gradient in every view: where its surface does not carry it
  // affinely, as in the input about its centre (bands of its composite would trace to specks).
  const bool opaque_stops = info.gradient && std::all_of(info.gradient->stops.begin(), info.gradient->stops.end(),
                                                         [](const GradientGeometry::Stop& s) { return s.alpha >= 0.999; });
  if (info.gradient && options.svg_gradients && (opaque_stops || t.see_through[label]))
    part.gradient_fill = GradientInView(view, *info.gradient, visible, box, options.frame,
                                        options.gradient_fit_delta_e);
  if (info.fades && options.svg_gradients && !part.gradient_fill)
    part.gradient_fill = BillboardGradientInView(view, *info.gradient, visible, box, info.bbox, options.frame);
  if (info.fades && !part.gradient_fill && !KeepFadingCore(view, box, traced, visible, shape, shape_box))
    return part;  // faint everywhere here: not drawn
  if (part.gradient_fill && info.fades) CloseFadingPinholes(shape, ss);
  if (info.image) part.image_fill = ImageInView(view, info.image->to_raster, visible, box, options.frame, options.image_fit_px);
  PartColors colors = part.gradient_fill || part.image_fill ? OneLayer(info.color, visible, box, part.visible_pixels)
                                         : ClusterPartColors(view, info, part.gradient, visible, box, part.visible_pixels, options);
  if (!own) ContinueLayersUnder(colors.layer_of, traced);
  cv::Mat layer_of_hi = colors.layer_of;  // only the upper layers read it, at tracing resolution
  if (t.hires && colors.clusters.size() > 1) cv::resize(colors.layer_of, layer_of_hi, box_hi.size(), 0, 0, cv::INTER_NEAREST);
  cv::Mat front_box = t.in_front(box_hi - t.in_front_box.tl());
  const cv::Rect front = (t.in_front_area & box_hi) - box_hi.tl();
  // The upper layers read the shape itself: with none, the bottom layer is built in place.
  std::vector<cv::Mat> masks(std::max<size_t>(1, colors.clusters.size()));
  for (size_t r = 1; r < masks.size(); ++r) masks[r] = UpperLayerMask(shape, layer_of_hi, r);
  masks[0] = masks.size() > 1 ? shape.clone() : shape;
  cv::Rect bottom_box;
  ExtendUnderFront(masks[0], shape_box, front_box, front, options.overlap_px * ss, bottom_box);
  for (size_t r = 0; r < colors.clusters.size(); ++r) {
    ColorLayer layer;
    layer.color = ToRgb(colors.clusters[r].center);
    layer.pixels = cv::countNonZero(colors.layer_of == uint8_t(r));
    const cv::Rect tight = r == 0 ? bottom_box : cv::boundingRect(masks[r]);
    if (tight.area() > 0) {
      const cv::Rect padded = (tight - cv::Point(1, 1) + cv::Size(2, 2)) & cv::Rect(0, 0, masks[r].cols, masks[r].rows);
      layer.subpaths = TraceMask(masks[r](padded), cv::Point2d(box_hi.x + padded.x, box_hi.y + padded.y), options.trace, ss,
                                 options.frame);
    }
    if (!layer.subpaths.empty()) part.layers.push_back(std::move(layer));
  }
  // The bottom mask adds to the shape only where front_box is set already: either gives the
  // same union. A see-through part is not in front: what is under it would show through it
  // where it ran on under it (the parts under it are traced whole).
  if (!shape_box.empty() && !t.see_through[label]) {
    front_box(shape_box) |= masks[0](shape_box);
    t.in_front_area |= shape_box + box_hi.tl();
  }
  return part;
}

// A see-through part over nothing shows at its opacity: its pixels are solid at half coverage,
// alpha >= 128 x its opacity (a glass at 0.5 over the background is alpha 127 where whole); a
// part that fades wherever it shows at all (its gradient draws the fade).
void AddSeeThroughCoverage(const ViewRender& view, const std::vector<Part>& parts, const std::vector<uint8_t>& see_through,
                           cv::Mat& solid) {
  if (std::none_of(see_through.begin(), see_through.end(), [](uint8_t s) { return s != 0; })) return;
  for (int y = 0; y < view.labels.rows; ++y) {
    const uint16_t* label = view.labels.ptr<uint16_t>(y);
    const cv::Vec4b* rgba = view.rgba.ptr<cv::Vec4b>(y);
    uint8_t* out = solid.ptr<uint8_t>(y);
    for (int x = 0; x < view.labels.cols; ++x) {
      const int l = label[x];
      if (out[x] || l <= 0 || size_t(l) > parts.size() || !see_through[size_t(l)]) continue;
      const Part& part = parts[size_t(l) - 1];
      if (rgba[x][3] > 0 && (part.fades || rgba[x][3] >= 128.0 * part.opacity)) out[x] = 255;
    }
  }
}

// With see-through decals (ViewRender::under_labels): the maps the other parts are traced from
// (ViewTracing::opaque_labels and opaque_samples), and the paint order: the other parts in the
// order of those maps, then the see-through ones over them in their own order. Without: the
// view's PartOrder.
std::vector<int> SeeThroughAware(ViewTracing& t, const std::vector<Part>& parts) {
  const ViewRender& view = t.view;
  t.see_through.assign(parts.size() + 1, 0);
  for (size_t i = 0; i < parts.size(); ++i) t.see_through[i + 1] = IsSeeThrough(parts[i]);
  if (view.under_labels.empty()) return PartOrder(view);
  const auto replace = [&](const cv::Mat& own, const cv::Mat& under) {
    cv::Mat out = own.clone(), beneath;
    under.convertTo(beneath, own.type());
    for (int y = 0; y < own.rows; ++y)
      for (int x = 0; x < own.cols; ++x) {
        const int label = own.depth() == CV_8U ? own.at<uint8_t>(y, x) : own.at<uint16_t>(y, x);
        if (label <= 0 || size_t(label) > parts.size() || !t.see_through[label]) continue;
        if (own.depth() == CV_8U) out.at<uint8_t>(y, x) = beneath.at<uint8_t>(y, x);
        else out.at<uint16_t>(y, x) = beneath.at<uint16_t>(y, x);
      }
    return out;
  };
  t.opaque_labels = replace(view.labels, view.under_labels);
  t.in_opaque.assign(parts.size() + 1, 0);
  for (int y = 0; y < t.opaque_labels.rows; ++y)
    for (int x = 0; x < t.opaque_labels.cols; ++x) {
      const int label = t.opaque_labels.at<uint16_t>(y, x);
      if (label > 0 && size_t(label) <= parts.size()) t.in_opaque[size_t(label)] = 1;
    }
  if (t.hires && !view.under_sample_labels.empty()) t.opaque_samples = replace(view.sample_labels, view.under_sample_labels);
  else t.opaque_samples = t.opaque_labels;
  ViewRender opaque_view;
  opaque_view.rgba = view.rgba;
  opaque_view.depth = view.depth;
  opaque_view.labels = t.opaque_labels;
  const auto see_through = [&](int label) { return label > 0 && size_t(label) <= parts.size() && t.see_through[label]; };
  std::vector<int> order;
  for (int label : PartOrder(opaque_view))
    if (!see_through(label)) order.push_back(label);
  for (int label : PartOrder(view))
    if (see_through(label)) order.push_back(label);
  return order;
}

}  // namespace

// Paper §3.4: each visible part of a view, back to front, becomes colour layers traced to
// paths; the bottom layer runs under the parts in front.
VectorView VectorizeView(const ViewRender& view, const std::vector<Part>& parts, const VectorizeOptions& options) {
  options.Check();
  VectorView out;
  out.size = view.rgba.cols;
  out.frame = options.frame;
  ViewTracing tracing(view);
  // Sub-pixel boundaries: trace the renderer's per-sample part ids when it kept them.
  tracing.hires = !view.sample_labels.empty() && view.supersample > 1;
  tracing.ss = tracing.hires ? view.supersample : 1;
  cv::Mat alpha;
  cv::extractChannel(view.rgba, alpha, 3);
  tracing.solid = alpha >= 128;  // antialiased silhouette pixels belong to the shape at coverage >= 0.5
  const std::vector<int> order = SeeThroughAware(tracing, parts);
  AddSeeThroughCoverage(view, parts, tracing.see_through, tracing.solid);
  std::vector<PartExtent> extents = VisibleExtents(view.labels, tracing.solid, parts.size());
  if (!tracing.opaque_labels.empty()) {  // a part under see-through decals: its whole shape
    const std::vector<PartExtent> whole = VisibleExtents(tracing.opaque_labels, tracing.solid, parts.size());
    for (size_t label = 1; label < extents.size(); ++label)
      if (!tracing.see_through[label] || tracing.in_opaque[label]) extents[label] = whole[label];
  }
  // The parts in front are kept only over the union of the parts' boxes: zeroing the whole
  // view at tracing resolution (3 MB at 591 px) was 1 % of a run.
  const cv::Rect frame(0, 0, view.labels.cols, view.labels.rows);
  cv::Rect boxes;
  for (size_t label = 1; label < extents.size(); ++label)
    if (extents[label].count > 0) boxes |= PartBox(extents[label], frame, options);
  tracing.in_front_box = cv::Rect(boxes.x * tracing.ss, boxes.y * tracing.ss, boxes.width * tracing.ss, boxes.height * tracing.ss);
  tracing.in_front = cv::Mat::zeros(tracing.in_front_box.size(), CV_8U);
  std::vector<PartVector> reversed;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int label = *it;
    if (label < 1 || label > static_cast<int>(parts.size()) || extents[label].count == 0) continue;
    PartVector part = VectorizePart(tracing, parts[label - 1], label, extents[label], options);
    if (!part.layers.empty()) reversed.push_back(std::move(part));
  }
  out.parts.assign(reversed.rbegin(), reversed.rend());
  return out;
}

}  // namespace svg360
