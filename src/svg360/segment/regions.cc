// Region work on label maps: the automatic key-frame segmentation, residual discovery for newly
// visible foreground (SVG360 §3.2, last step) and speckle removal.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "svg360/segment/segment.h"
#include "svg360/segment/segment_internal.h"
#include "svg360/util/error.h"
#include "svg360/util/opencv_extra.h"

namespace svg360 {

cv::Mat Foreground(const cv::Mat& rgba) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  return alpha > 0;
}

void FillFromNearest(cv::Mat& labels, const cv::Mat& foreground) {
  const cv::Mat labelled = labels != 0;
  segment_internal::CopyFromNearest<uint16_t>(labels, labelled, foreground & ~labelled);
}

namespace segment_internal {

Rgb MeanColor(const cv::Mat& rgba, const cv::Mat& mask) {
  const cv::Scalar m = cv::mean(rgba, mask);
  return {cv::saturate_cast<uint8_t>(m[0]), cv::saturate_cast<uint8_t>(m[1]), cv::saturate_cast<uint8_t>(m[2])};
}

std::map<int, int> BorderCounts(const cv::Mat& labels, const cv::Mat& region, const cv::Rect& box) {
  std::map<int, int> counts;
  const cv::Rect frame(0, 0, labels.cols, labels.rows);
  const cv::Rect grown = (box - cv::Point(1, 1) + cv::Size(2, 2)) & frame;
  for (int y = grown.y; y < grown.y + grown.height; ++y) {
    for (int x = grown.x; x < grown.x + grown.width; ++x) {
      if (!region.at<uint8_t>(y, x)) continue;
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const cv::Point q(x + d.x, y + d.y);
        if (!frame.contains(q) || region.at<uint8_t>(q)) continue;
        const int l = labels.at<uint16_t>(q);
        if (l != 0) counts[l]++;
      }
    }
  }
  return counts;
}

cv::Mat PieceMask(const cv::Mat& components, int id, const cv::Rect& box) {
  cv::Mat piece = cv::Mat::zeros(components.size(), CV_8U);
  piece(box).setTo(255, components(box) == id);
  return piece;
}

std::vector<Component> LabelComponents(const cv::Mat& labels, cv::Mat& ids) {
  CheckInvariant(labels.type() == CV_16U, "LabelComponents expects CV_16U");
  ids = cv::Mat(labels.size(), CV_32S, cv::Scalar(0));
  std::vector<Component> components;
  std::vector<cv::Point> stack;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int label = labels.at<uint16_t>(y, x);
      if (label == 0 || ids.at<int>(y, x) != 0) continue;
      Component c;
      c.label = label;
      const int id = int(components.size()) + 1;
      int x0 = x, x1 = x, y0 = y, y1 = y;
      stack.assign(1, {x, y});
      ids.at<int>(y, x) = id;
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        ++c.area;
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = p.x + dx, qy = p.y + dy;
            if (qx < 0 || qy < 0 || qx >= labels.cols || qy >= labels.rows) continue;
            if (labels.at<uint16_t>(qy, qx) != label || ids.at<int>(qy, qx) != 0) continue;
            ids.at<int>(qy, qx) = id;
            stack.push_back({qx, qy});
          }
      }
      c.box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
      components.push_back(c);
    }
  return components;
}

std::map<int, int> ComponentBorder(const cv::Mat& labels, const cv::Mat& ids, int id, const cv::Rect& box,
                                   const cv::Mat& depth, double depth_step) {
  std::map<int, int> counts;
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (ids.at<int>(y, x) != id) continue;
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const int qx = x + d.x, qy = y + d.y;
        if (qx < 0 || qy < 0 || qx >= labels.cols || qy >= labels.rows || ids.at<int>(qy, qx) == id) continue;
        const int l = labels.at<uint16_t>(qy, qx);
        if (l == 0) continue;
        if (!depth.empty() && !(std::abs(depth.at<float>(y, x) - depth.at<float>(qy, qx)) <= depth_step)) continue;
        counts[l]++;
      }
    }
  return counts;
}

int LongestBorder(const std::map<int, int>& counts) {
  int best = 0, most = 0;
  for (const auto& [label, count] : counts)
    if (count > most) {  // ties: the lower label (map order), deterministic
      most = count;
      best = label;
    }
  return best;
}

}  // namespace segment_internal

using namespace segment_internal;

void RemoveSpeckles(cv::Mat& labels, int min_pixels) {
  if (min_pixels <= 1) return;
  cv::Mat ids;
  const std::vector<Component> components = LabelComponents(labels, ids);
  for (size_t c = 0; c < components.size(); ++c) {
    if (components[c].area >= min_pixels) continue;
    const int id = int(c) + 1;
    const int into = LongestBorder(ComponentBorder(labels, ids, id, components[c].box));
    if (into == 0) continue;
    const cv::Rect box = components[c].box;
    for (int y = box.y; y < box.y + box.height; ++y)
      for (int x = box.x; x < box.x + box.width; ++x)
        if (ids.at<int>(y, x) == id) labels.at<uint16_t>(y, x) = uint16_t(into);
  }
}

void DiscoverResiduals(const cv::Mat& rgba, cv::Mat& labels, std::vector<FamilyPart>& parts, int view_index,
                       const SegmentOptions& options, cv::Mat* provisional, const cv::Mat& depth, double depth_step) {
  if (provisional) *provisional = cv::Mat::zeros(labels.size(), CV_8U);
  const cv::Mat foreground = Foreground(rgba);
  const int64_t foreground_pixels = cv::countNonZero(foreground);
  const cv::Mat unlabelled = foreground & (labels == 0);
  if (cv::countNonZero(unlabelled) == 0) return;
  const double small = options.small_region_share * double(foreground_pixels);
  // Newly visible foreground can span several parts: split it into colour regions first, then
  // take each region's connected pieces.
  cv::Mat residual_rgba = rgba.clone();
  residual_rgba.setTo(cv::Scalar(0, 0, 0, 0), ~unlabelled);
  if (!depth.empty()) {
    // Cut along depth jumps: the pixel on the far side of each jump leaves the pieces (it is
    // filled from its neighbours at the end).
    cv::Mat cut(labels.size(), CV_8U, cv::Scalar(0));
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x) {
        if (!unlabelled.at<uint8_t>(y, x)) continue;
        const float d = depth.at<float>(y, x);
        for (const cv::Point step : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
          const int qx = x + step.x, qy = y + step.y;
          if (qx < 0 || qy < 0 || qx >= labels.cols || qy >= labels.rows) continue;
          const float e = depth.at<float>(qy, qx);
          if (std::isfinite(e) && d - e > depth_step) cut.at<uint8_t>(y, x) = 255;
        }
      }
    residual_rgba.setTo(cv::Scalar(0, 0, 0, 0), cut);
  }
  SegmentOptions split = options;
  split.small_region_share = 0;  // keep small colour regions: they are decided below
  cv::Mat colour_regions(labels.size(), CV_16U, cv::Scalar(0));
  const cv::Rect residual_box = cv::boundingRect(unlabelled);  // segment only where it is needed
  AutoSegment(residual_rgba(residual_box).clone(), split).copyTo(colour_regions(residual_box));
  cv::Mat components;  // pieces: connected parts of one colour region
  const std::vector<Component> pieces = LabelComponents(colour_regions, components);
  const int n = int(pieces.size()) + 1;
  // Largest pieces first, so a big new part exists before the small pieces around it look for a
  // neighbour.
  std::vector<int> order(n - 1);
  std::iota(order.begin(), order.end(), 1);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return pieces[a - 1].area > pieces[b - 1].area; });
  std::map<int, Lab> view_color;  // each bordering part's colour as this view shows it
  auto color_in_view = [&](int label) {
    auto found = view_color.find(label);
    if (found != view_color.end()) return found->second;
    const cv::Mat mask = labels == label;
    const Lab lab = cv::countNonZero(mask) > 0 ? ToLab(MeanColor(rgba, mask)) : ToLab(parts[label - 1].color);
    return view_color.emplace(label, lab).first->second;
  };
  for (int c : order) {
    const int area = pieces[c - 1].area;
    const cv::Rect box = pieces[c - 1].box;
    const cv::Mat piece = PieceMask(components, c, box);
    std::map<int, int> border = ComponentBorder(labels, components, c, box, depth, depth_step);
    if (border.empty()) border = ComponentBorder(labels, components, c, box);  // no continuous border
    if (area < small && !border.empty()) {
      const int into = LongestBorder(border);
      if (provisional && DeltaE2000(ToLab(MeanColor(rgba(box), piece(box))), color_in_view(into)) > options.extend_delta_e)
        (*provisional)(box).setTo(255, piece(box));
      labels(box).setTo(into, piece(box));
      continue;
    }
    if (area < small) {  // an island with no labelled neighbour yet: decide after the big ones
      continue;
    }
    const Rgb mean = MeanColor(rgba(box), piece(box));
    const Lab lab = ToLab(mean);
    // The bordering part of the closest colour; parts of (nearly) the same colour, as a handle
    // and the pot it is on, are told apart by the longer shared border.
    int best = 0;
    double best_delta = options.extend_delta_e;
    for (const auto& [label, count] : border) best_delta = std::min(best_delta, DeltaE2000(lab, color_in_view(label)));
    int longest = 0;
    for (const auto& [label, count] : border) {
      if (DeltaE2000(lab, color_in_view(label)) < std::min(options.extend_delta_e, best_delta + 3.0) && count > longest) {
        longest = count;
        best = label;
      }
    }
    if (best == 0) {
      FamilyPart part;
      part.label = static_cast<int>(parts.size()) + 1;
      part.color = mean;
      part.discovered_in = view_index;
      parts.push_back(part);
      best = part.label;
      view_color[best] = lab;
    }
    labels(box).setTo(best, piece(box));
  }
  const cv::Mat before_fill = labels == 0;
  FillFromNearest(labels, foreground);
  if (provisional) *provisional |= before_fill & foreground;
  if (cv::countNonZero(foreground & (labels == 0)) > 0) {  // nothing labelled at all: one new part
    FamilyPart part;
    part.label = static_cast<int>(parts.size()) + 1;
    part.color = MeanColor(rgba, foreground);
    part.discovered_in = view_index;
    parts.push_back(part);
    labels.setTo(part.label, foreground & (labels == 0));
  }
}

namespace {

// AutoSegment's step 1: Felzenszwalb & Huttenlocher's graph segmentation on the colours over
// white; each connected foreground piece of a region becomes a label (CV_16U, 1..count).
cv::Mat GraphRegions(const cv::Mat& rgba, const cv::Mat& foreground, const SegmentOptions& options, int& count) {
  cv::Mat rgb(rgba.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      const int a = p[3];
      for (int c = 0; c < 3; ++c) rgb.at<cv::Vec3b>(y, x)[c] = uint8_t((p[c] * a + 255 * (255 - a) + 127) / 255);
    }
  const cv::Mat regions = GraphSegmentation(rgb, 0.5, float(options.felzenszwalb_k), 20);
  int next = 0;
  std::map<int, int> relabel;
  cv::Mat region_labels(rgba.size(), CV_32S, cv::Scalar(0));
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x)
      if (foreground.at<uint8_t>(y, x)) {
        auto [it, fresh] = relabel.emplace(regions.at<int>(y, x), next + 1);
        if (fresh) ++next;
        region_labels.at<int>(y, x) = it->second;
      }
  CheckInvariant(next < 65535, "AutoSegment: too many regions");
  cv::Mat labels;
  region_labels.convertTo(labels, CV_16U);
  count = next;
  return labels;
}

// Step 2: adjacent regions of close colour (CIEDE2000 of their mean colours below
// auto_merge_delta_e) merged, closest pair first (union-find over the adjacency).
void MergeCloseRegions(const cv::Mat& rgba, cv::Mat& labels, int count, const SegmentOptions& options) {
  std::vector<int> parent(count + 1);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int a) { return parent[a] == a ? a : parent[a] = find(parent[a]); };
  std::vector<double> sum_r(count + 1), sum_g(count + 1), sum_b(count + 1), pixels(count + 1);
  std::map<std::pair<int, int>, int> adjacency;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int a = labels.at<uint16_t>(y, x);
      if (a == 0) continue;
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      sum_r[a] += p[0], sum_g[a] += p[1], sum_b[a] += p[2], pixels[a] += 1;
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(0, 1)}) {
        if (x + d.x >= labels.cols || y + d.y >= labels.rows) continue;
        const int b = labels.at<uint16_t>(y + d.y, x + d.x);
        if (b != 0 && b != a) adjacency[{std::min(a, b), std::max(a, b)}]++;
      }
    }
  auto lab_of = [&](int r) {
    return ToLab(Rgb{uint8_t(sum_r[r] / pixels[r] + 0.5), uint8_t(sum_g[r] / pixels[r] + 0.5), uint8_t(sum_b[r] / pixels[r] + 0.5)});
  };
  while (true) {
    double best = options.auto_merge_delta_e;
    std::pair<int, int> pick{0, 0};
    for (const auto& [pair, shared] : adjacency) {
      const int a = find(pair.first), b = find(pair.second);
      if (a == b) continue;
      const double delta = DeltaE2000(lab_of(a), lab_of(b));
      if (delta < best) best = delta, pick = {a, b};
    }
    if (pick.first == 0) break;
    const auto [a, b] = pick;
    parent[b] = a;
    sum_r[a] += sum_r[b], sum_g[a] += sum_g[b], sum_b[a] += sum_b[b], pixels[a] += pixels[b];
  }
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      uint16_t& l = labels.at<uint16_t>(y, x);
      if (l) l = uint16_t(find(l));
    }
}

// Areas and bounding boxes of the labels (index = label), in one scan.
void MeasureLabels(const cv::Mat& labels, std::vector<int>& area, std::vector<cv::Rect>& box) {
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  area.assign(size_t(max_label) + 1, 0);
  box.assign(size_t(max_label) + 1, cv::Rect());
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<uint16_t>(y, x);
      if (!l) continue;
      box[l] = area[l]++ ? (box[l] | cv::Rect(x, y, 1, 1)) : cv::Rect(x, y, 1, 1);
    }
}

// The labels present, largest area first (ties in label order).
std::vector<int> LargestFirst(const std::vector<int>& area) {
  std::vector<int> order;
  for (int l = 1; l < int(area.size()); ++l)
    if (area[l] > 0) order.push_back(l);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b]; });
  return order;
}

// Step 3, the paper's filters after the tiny regions are gone: a region whose morphologically
// closed mask lies mostly (> 0.8) inside a larger region's closed mask is suppressed into it
// (non-maximum suppression of heavily overlapping masks).
void SuppressOverlappingRegions(cv::Mat& labels) {
  std::vector<int> area;
  std::vector<cv::Rect> box;
  MeasureLabels(labels, area, box);
  const std::vector<int> order = LargestFirst(area);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  const cv::Rect frame(0, 0, labels.cols, labels.rows);
  std::vector<cv::Mat> closed(order.size());  // each within its padded box
  std::vector<cv::Rect> roi(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    roi[i] = (box[order[i]] - cv::Point(4, 4) + cv::Size(8, 8)) & frame;
    cv::morphologyEx(labels(roi[i]) == order[i], closed[i], cv::MORPH_CLOSE, kernel);
  }
  for (size_t i = order.size(); i-- > 1;) {
    const double own = cv::countNonZero(closed[i]);
    for (size_t j = 0; j < i; ++j) {
      const cv::Rect both = roi[i] & roi[j];
      if (both.area() == 0) continue;
      const cv::Mat a = closed[i](both - roi[i].tl()), b = closed[j](both - roi[j].tl());
      if (cv::countNonZero(a & b) > 0.8 * own) {
        labels(roi[i]).setTo(order[j], labels(roi[i]) == order[i]);
        break;
      }
    }
  }
}

// Step 4: the regions numbered 1..R, largest first.
void NumberLargestFirst(cv::Mat& labels) {
  std::vector<int> area;
  std::vector<cv::Rect> box;
  MeasureLabels(labels, area, box);
  const std::vector<int> order = LargestFirst(area);
  std::vector<uint16_t> rank(area.size(), 0);
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = uint16_t(i + 1);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      uint16_t& l = labels.at<uint16_t>(y, x);
      l = rank[l];
    }
}

}  // namespace

cv::Mat AutoSegment(const cv::Mat& rgba, const SegmentOptions& options) {
  const cv::Mat foreground = Foreground(rgba);
  const int64_t foreground_pixels = cv::countNonZero(foreground);
  if (foreground_pixels == 0) return cv::Mat(rgba.size(), CV_16U, cv::Scalar(0));
  int count = 0;
  cv::Mat labels = GraphRegions(rgba, foreground, options, count);
  MergeCloseRegions(rgba, labels, count, options);
  // Tiny regions join a neighbour before the overlap filter.
  RemoveSpeckles(labels, std::max(4, int(options.small_region_share * double(foreground_pixels))));
  SuppressOverlappingRegions(labels);
  NumberLargestFirst(labels);
  return labels;
}

}  // namespace svg360
