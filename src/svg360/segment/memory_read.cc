// The two memory reads of the propagation (SVG360 §3.2): geometric, where depth and cameras
// are known, and by appearance, where only colours are.
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <opencv2/imgproc.hpp>

#include "svg360/segment/segment.h"
#include "svg360/segment/segment_internal.h"
#include "svg360/util/error.h"
#include "svg360/util/opencv_extra.h"

namespace svg360 {

namespace {

// CIELAB distance under which two layers' colours count as the same for the key-view prior.
constexpr float kSameColour = 3.f;

// Where channel `c` of a CV_8UC4 image is at least `threshold` (CV_8U mask).
cv::Mat ChannelAtLeast(const cv::Mat& rgba, int c, int threshold) {
  cv::Mat channel;
  cv::extractChannel(rgba, channel, c);
  return channel >= threshold;
}

double AngleWeight(const ViewAngle& a, const ViewAngle& b, const SegmentOptions& options) {
  return std::exp(-AngularDistanceDeg(a, b) / options.angle_falloff_deg);
}

// A handful of (label, weight) votes; the label with the most weight wins (ties: lower label).
struct Ballot {
  std::array<std::pair<uint16_t, float>, 16> votes;
  int n = 0;
  float total = 0;
  void Add(uint16_t label, float weight) {
    total += weight;
    for (int i = 0; i < n; ++i)
      if (votes[i].first == label) {
        votes[i].second += weight;
        return;
      }
    if (n < int(votes.size())) votes[n++] = {label, weight};
  }
  std::pair<uint16_t, float> Winner() const {
    uint16_t best = 0;
    float weight = 0;
    for (int i = 0; i < n; ++i)
      if (votes[i].second > weight || (votes[i].second == weight && votes[i].first < best)) {
        best = votes[i].first;
        weight = votes[i].second;
      }
    return {best, total > 0 ? weight / total : 0.f};
  }
};

}  // namespace

cv::Mat LabOverWhite(const cv::Mat& rgba) {
  cv::Mat rgb(rgba.size(), CV_32FC3);
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      const float a = p[3] / 255.f;
      rgb.at<cv::Vec3f>(y, x) = {(p[0] * a + 255 * (1 - a)) / 255.f, (p[1] * a + 255 * (1 - a)) / 255.f,
                                 (p[2] * a + 255 * (1 - a)) / 255.f};
    }
  cv::Mat lab;
  cv::cvtColor(rgb, lab, cv::COLOR_RGB2Lab);
  return lab;
}

cv::Mat GeometricRead(const SegmentView& target, const std::vector<const SegmentView*>& memory,
                      const std::vector<const cv::Mat*>& memory_labels, const SegmentOptions& options,
                      cv::Mat* confidence, const std::vector<float>& view_weights,
                      const std::vector<const cv::Mat*>& memory_trust) {
  CheckInvariant(memory.size() == memory_labels.size(), "GeometricRead: one label map per memory view");
  CheckInvariant(view_weights.empty() || view_weights.size() == memory.size(), "GeometricRead: one weight per memory view");
  CheckInvariant(!target.depth.empty(), "GeometricRead needs the target's depth");
  const int rows = target.rgba.rows, cols = target.rgba.cols;
  cv::Mat labels(rows, cols, CV_16U, cv::Scalar(0));
  cv::Mat share(rows, cols, CV_32F, cv::Scalar(0));
  std::vector<float> weights;
  for (const SegmentView* m : memory) weights.push_back(float(AngleWeight(target.view, m->view, options)));
  if (!view_weights.empty()) weights = view_weights;
  const double tolerance = options.depth_tolerance_px / target.camera.scale();
  const float color_tolerance2 = float(options.color_tolerance * options.color_tolerance);
  auto lab_of = [](const SegmentView& v) { return v.lab.empty() ? LabOverWhite(v.rgba) : v.lab; };
  const cv::Mat target_lab = lab_of(target);
  std::vector<cv::Mat> memory_lab;
  for (const SegmentView* m : memory) memory_lab.push_back(lab_of(*m));
  tbb::parallel_for(0, rows, [&](int y) {
    for (int x = 0; x < cols; ++x) {
      const float d = target.depth.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      const Eigen::Vector3d point = target.camera.Unproject(x + 0.5, y + 0.5, d);
      const cv::Vec3f color = target_lab.at<cv::Vec3f>(y, x);
      Ballot ballot;
      for (size_t m = 0; m < memory.size(); ++m) {
        const SegmentView& view = *memory[m];
        const Eigen::Vector3d q = view.camera.Project(point);
        const int px = int(std::floor(q.x())), py = int(std::floor(q.y()));
        // The occlusion test over the 3x3 pixels around the projection (depth varies fast on
        // surfaces seen at a grazing angle): the best depth match decides, if it matches at all.
        double best = tolerance;
        uint16_t label = 0;
        float trust = 1;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = px + dx, v = py + dy;
            if (u < 0 || v < 0 || u >= view.depth.cols || v >= view.depth.rows) continue;
            const double gap = std::abs(double(view.depth.at<float>(v, u)) - q.z()) + 1e-6 * (std::abs(dx) + std::abs(dy));
            const uint16_t l = memory_labels[m]->at<uint16_t>(v, u);
            const cv::Vec3f diff = memory_lab[m].at<cv::Vec3f>(v, u) - color;
            if (l != 0 && gap <= best && diff.dot(diff) <= color_tolerance2) {
              best = gap;
              label = l;
              if (!memory_trust.empty() && memory_trust[m]) trust = memory_trust[m]->at<float>(v, u);
            }
          }
        if (label != 0) ballot.Add(label, weights[m] * trust);
      }
      const auto [winner, winner_share] = ballot.Winner();
      share.at<float>(y, x) = winner_share;
      if (winner != 0 && winner_share >= options.min_vote_share) labels.at<uint16_t>(y, x) = winner;
    }
  });
  if (confidence) *confidence = share;
  return labels;
}

std::vector<KeyLayer> KeyLayersFromInput(const std::vector<std::pair<cv::Rect, cv::Mat>>& layers, double k,
                                         cv::Point2d offset, cv::Size view_size, double decal_inside) {
  CheckInvariant(k > 0, "KeyLayersFromInput: bad frame");
  std::vector<KeyLayer> out;
  const cv::Rect frame(cv::Point(0, 0), view_size);
  for (size_t i = 0; i < layers.size(); ++i) {
    const auto& [roi, rgba] = layers[i];
    if (roi.empty() || rgba.empty()) continue;
    // The roi's corners in view pixels (continuous coordinates), grown by a pixel.
    const double x0 = offset.x + k * roi.x, y0 = offset.y + k * roi.y;
    const cv::Rect target = cv::Rect(cv::Point(int(std::floor(x0)) - 1, int(std::floor(y0)) - 1),
                                     cv::Point(int(std::ceil(x0 + k * roi.width)) + 1, int(std::ceil(y0 + k * roi.height)) + 1)) &
                            frame;
    if (target.empty()) continue;
    // Pixel centres: view (X + 0.5) = x0 + k (u + 0.5), u in the roi crop.
    const cv::Matx23d forward(k, 0, x0 - target.x + 0.5 * k - 0.5, 0, k, y0 - target.y + 0.5 * k - 0.5);
    KeyLayer layer;
    layer.label = int(i) + 1;
    layer.roi = target;
    cv::warpAffine(rgba, layer.rgba, forward, target.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0, 0));
    layer.host = layer.label;
    // A decal lies decal_inside inside one earlier layer: it goes where its host goes.
    const cv::Mat mine = ChannelAtLeast(layer.rgba, 3, 128);
    const int area = cv::countNonZero(mine);
    for (size_t j = out.size(); area > 0 && j-- > 0;) {
      const cv::Rect both = layer.roi & out[j].roi;
      if (both.empty()) continue;
      const cv::Mat theirs = ChannelAtLeast(out[j].rgba(both - out[j].roi.tl()), 3, 128);
      if (cv::countNonZero(theirs & mine(both - layer.roi.tl())) >= decal_inside * area) {
        layer.host = out[j].host;
        break;
      }
    }
    out.push_back(std::move(layer));
  }
  return out;
}

int KeyProjectionRead(const SegmentView& target, const SegmentView& key, const cv::Mat& key_labels,
                      const std::vector<KeyLayer>& key_layers, cv::Mat& labels, const SegmentOptions& options) {
  CheckInvariant(!target.depth.empty() && !key.depth.empty(), "KeyProjectionRead needs depth");
  const float color_tolerance2 = float(options.color_tolerance * options.color_tolerance);
  const double on_surface = options.depth_tolerance_px / key.camera.scale();
  const cv::Mat target_lab = target.lab.empty() ? LabOverWhite(target.rgba) : target.lab;
  const cv::Mat key_lab = key.lab.empty() ? LabOverWhite(key.rgba) : key.lab;
  // Each layer's colours as the drawing shows them with the layers under it (a half-transparent
  // decal over its body), in CIELAB over white: composited bottom up, read in the layer's roi.
  std::vector<cv::Mat> layer_lab;
  {
    cv::Mat canvas(key.rgba.size(), CV_32FC4, cv::Scalar(0, 0, 0, 0));  // premultiplied
    for (const KeyLayer& layer : key_layers) {
      cv::Mat region = canvas(layer.roi);
      for (int y = 0; y < region.rows; ++y)
        for (int x = 0; x < region.cols; ++x) {
          const cv::Vec4b p = layer.rgba.at<cv::Vec4b>(y, x);
          const float a = p[3] / 255.f;
          cv::Vec4f& c = region.at<cv::Vec4f>(y, x);
          for (int k = 0; k < 3; ++k) c[k] = p[k] / 255.f * a + c[k] * (1 - a);
          c[3] = a + c[3] * (1 - a);
        }
      cv::Mat over_white(region.size(), CV_32FC3);
      for (int y = 0; y < region.rows; ++y)
        for (int x = 0; x < region.cols; ++x) {
          const cv::Vec4f c = region.at<cv::Vec4f>(y, x);
          over_white.at<cv::Vec3f>(y, x) = {c[0] + 1 - c[3], c[1] + 1 - c[3], c[2] + 1 - c[3]};
        }
      cv::Mat lab;
      cv::cvtColor(over_white, lab, cv::COLOR_RGB2Lab);
      layer_lab.push_back(lab);
    }
  }
  const Eigen::Vector3d toward_key = key.camera.ToCamera();
  std::vector<int> counts(labels.rows, 0);
  tbb::parallel_for(0, labels.rows, [&](int y) {
    for (int x = 0; x < labels.cols; ++x) {
      if (labels.at<uint16_t>(y, x) != 0) continue;
      const float d = target.depth.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      const Eigen::Vector3d point = target.camera.Unproject(x + 0.5, y + 0.5, d);
      const Eigen::Vector3d q = key.camera.Project(point);
      const int u = int(std::floor(q.x())), v = int(std::floor(q.y()));
      if (u < 0 || v < 0 || u >= key_labels.cols || v >= key_labels.rows) continue;
      const cv::Vec3f color = target_lab.at<cv::Vec3f>(y, x);
      auto agrees = [&](const cv::Vec3f& other) {
        const cv::Vec3f diff = other - color;
        return diff.dot(diff) <= color_tolerance2;
      };
      uint16_t label = 0;
      const float key_depth = key.depth.at<float>(v, u);
      const uint16_t key_label = key_labels.at<uint16_t>(v, u);
      if (key_layers.empty() || (std::isfinite(key_depth) && q.z() <= key_depth + on_surface)) {
        if (key_label != 0 && agrees(key_lab.at<cv::Vec3f>(v, u))) label = key_label;
      } else {
        // Is the surface here turned toward view 0? Its normal from the neighbouring depths,
        // oriented toward the target camera.
        auto at = [&](int px, int py) -> std::optional<Eigen::Vector3d> {
          if (px < 0 || py < 0 || px >= labels.cols || py >= labels.rows) return std::nullopt;
          const float e = target.depth.at<float>(py, px);
          if (!std::isfinite(e)) return std::nullopt;
          return target.camera.Unproject(px + 0.5, py + 0.5, e);
        };
        const auto right = at(x + 1, y) ? at(x + 1, y) : at(x - 1, y), down = at(x, y + 1) ? at(x, y + 1) : at(x, y - 1);
        bool back = true;
        if (right && down) {
          Eigen::Vector3d normal = (*right - point).cross(*down - point);
          if (normal.dot(target.camera.ToCamera()) < 0) normal = -normal;
          back = normal.dot(toward_key) < 0;
        }
        // The layers under (u, v) in the order met: bodies bottom up from behind, top down from
        // the front (past the one view 0 shows); within a body, its decals top down, then it.
        std::vector<int> stack;
        for (size_t i = key_layers.size(); i-- > 0;) {
          const KeyLayer& layer = key_layers[i];
          if (layer.roi.contains({u, v}) && layer.rgba.at<cv::Vec4b>(v - layer.roi.y, u - layer.roi.x)[3] >= 128)
            stack.push_back(int(i));
        }
        if (!back && !stack.empty() && key_layers[stack.front()].label == key_label) stack.erase(stack.begin());
        std::stable_sort(stack.begin(), stack.end(), [&](int a, int b) {
          const int ha = key_layers[a].host, hb = key_layers[b].host;
          return back ? ha < hb : ha > hb;
        });
        // The closest colour wins; nearly equal ones (a fin of its body's colour) go to the first
        // met in that order.
        float best = color_tolerance2;
        for (int i : stack) {
          const KeyLayer& layer = key_layers[i];
          const cv::Vec3f diff = layer_lab[i].at<cv::Vec3f>(v - layer.roi.y, u - layer.roi.x) - color;
          const float distance2 = diff.dot(diff);
          if (distance2 <= best && (label == 0 || std::sqrt(distance2) < std::sqrt(best) - kSameColour)) {
            best = distance2;
            label = uint16_t(layer.label);
          }
        }
      }
      if (label != 0) {
        labels.at<uint16_t>(y, x) = label;
        ++counts[y];
      }
    }
  });
  return std::accumulate(counts.begin(), counts.end(), 0);
}

SuperpixelKeys ComputeSuperpixelKeys(const cv::Mat& rgba, const SegmentOptions& options) {
  SuperpixelKeys out;
  const cv::Mat foreground = Foreground(rgba);
  out.ids = cv::Mat(rgba.size(), CV_32S, cv::Scalar(-1));
  if (cv::countNonZero(foreground) == 0) return out;
  // CIELAB over white (antialiased edges keep their visible colour).
  const cv::Mat lab = LabOverWhite(rgba);
  const int side = std::max(4, int(std::lround(options.superpixel_px * rgba.cols / 512.0)));
  // SLIC converges in a few iterations; 10 costs twice as much for the same keys.
  int superpixels = 0;
  const cv::Mat raw = SlicoSuperpixels(lab, side, 5, 25, superpixels);
  const cv::Rect box = cv::boundingRect(foreground);
  std::vector<int> index(superpixels + 1, -1);
  std::vector<std::array<double, 5>> sums;
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      if (!foreground.at<uint8_t>(y, x)) continue;
      const int s = std::clamp(raw.at<int>(y, x), 0, int(index.size()) - 1);
      if (index[s] < 0) {
        index[s] = int(sums.size());
        sums.push_back({0, 0, 0, 0, 0});
        out.pixels.push_back(0);
      }
      const int i = index[s];
      out.ids.at<int>(y, x) = i;
      const cv::Vec3f c = lab.at<cv::Vec3f>(y, x);
      sums[i][0] += c[0], sums[i][1] += c[1], sums[i][2] += c[2];
      sums[i][3] += (x + 0.5 - box.x) / box.width;
      sums[i][4] += (y + 0.5 - box.y) / box.height;
      out.pixels[i]++;
    }
  for (size_t i = 0; i < sums.size(); ++i) {
    const double n = out.pixels[i];
    out.keys.push_back({float(sums[i][0] / n), float(sums[i][1] / n), float(sums[i][2] / n),
                        float(options.position_weight * sums[i][3] / n), float(options.position_weight * sums[i][4] / n)});
  }
  return out;
}

cv::Mat AppearanceRead(const SegmentView& target, const SuperpixelKeys& target_keys,
                       const std::vector<const SegmentView*>& memory, const std::vector<const SuperpixelKeys*>& memory_keys,
                       const std::vector<const cv::Mat*>& memory_labels, const SegmentOptions& options,
                       cv::Mat* confidence) {
  CheckInvariant(memory.size() == memory_keys.size() && memory.size() == memory_labels.size(),
                 "AppearanceRead: keys and labels for every memory view");
  // Every memory superpixel with the majority label of its pixels.
  struct Entry {
    std::array<float, 5> key;
    uint16_t label;
    float weight;
  };
  std::vector<Entry> entries;
  for (size_t m = 0; m < memory.size(); ++m) {
    const SuperpixelKeys& keys = *memory_keys[m];
    std::vector<Ballot> counts(keys.keys.size());
    for (int y = 0; y < keys.ids.rows; ++y)
      for (int x = 0; x < keys.ids.cols; ++x) {
        const int s = keys.ids.at<int>(y, x);
        const uint16_t l = memory_labels[m]->at<uint16_t>(y, x);
        if (s >= 0 && l != 0) counts[s].Add(l, 1.f);
      }
    const float weight = float(AngleWeight(target.view, memory[m]->view, options));
    for (size_t s = 0; s < keys.keys.size(); ++s) {
      if (counts[s].n == 0) continue;
      entries.push_back({keys.keys[s], counts[s].Winner().first, weight});
    }
  }
  const size_t n = target_keys.keys.size();
  std::vector<uint16_t> label_of(n, 0);
  std::vector<float> share_of(n, 0);
  const double reject = std::pow(2.5 * options.extend_delta_e, 2);
  const int top_k = options.appearance_top_k;
  tbb::parallel_for(size_t(0), n, [&](size_t s) {
    const auto& key = target_keys.keys[s];
    std::vector<std::pair<float, int>> nearest;  // (squared distance, entry)
    nearest.reserve(entries.size());
    for (size_t e = 0; e < entries.size(); ++e) {
      float d = 0;
      for (int c = 0; c < 5; ++c) d += (key[c] - entries[e].key[c]) * (key[c] - entries[e].key[c]);
      nearest.push_back({d, int(e)});
    }
    if (nearest.empty()) return;
    const size_t k = std::min(nearest.size(), size_t(top_k));
    std::partial_sort(nearest.begin(), nearest.begin() + k, nearest.end());
    if (nearest.front().first > reject) return;
    Ballot ballot;
    for (size_t i = 0; i < k; ++i) {
      const Entry& e = entries[nearest[i].second];
      ballot.Add(e.label, e.weight * std::exp(-(nearest[i].first - nearest.front().first) / float(options.appearance_temperature)));
    }
    const auto [winner, winner_share] = ballot.Winner();
    share_of[s] = winner_share;
    if (winner_share >= options.min_vote_share) label_of[s] = winner;
  });
  cv::Mat labels(target.rgba.size(), CV_16U, cv::Scalar(0));
  cv::Mat share(target.rgba.size(), CV_32F, cv::Scalar(0));
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int s = target_keys.ids.at<int>(y, x);
      if (s < 0) continue;
      labels.at<uint16_t>(y, x) = label_of[s];
      share.at<float>(y, x) = share_of[s];
    }
  if (confidence) *confidence = share;
  return labels;
}

}  // namespace svg360
