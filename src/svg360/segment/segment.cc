// The propagation driver (SVG360 §3.2): key frame, schedule, memory, read, residuals, merge.
#include "svg360/segment/segment.h"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <opencv2/imgproc.hpp>

#include "svg360/segment/segment_internal.h"
#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360 {

using namespace segment_internal;

void SegmentOptions::Check() const {
  CheckOption(memory_views >= 1 && memory_views <= 16, "--memory-views", "must be 1 to 16");
  CheckOption(memory_radius_deg > 0 && memory_radius_deg <= 180, "--memory-radius", "must be in (0, 180] degrees");
  CheckOption(angle_falloff_deg > 0, "--angle-falloff", "must be positive");
  CheckOption(depth_tolerance_px > 0 && depth_tolerance_px <= 100, "--depth-tolerance", "must be in (0, 100] pixels");
  CheckOption(depth_step_px > 0 && depth_step_px <= 100, "--depth-step", "must be in (0, 100] pixels");
  CheckOption(color_tolerance > 0, "--color-tolerance", "must be positive");
  CheckOption(min_vote_share > 0 && min_vote_share <= 1, "--min-vote-share", "must be in (0, 1]");
  CheckOption(hull_resolution >= 16 && hull_resolution <= 1024, "--hull-resolution", "must be 16 to 1024");
  CheckOption(key_view_weight >= 0, "--key-view-weight", "must be >= 0");
  CheckOption(key_prior_trust >= 0 && key_prior_trust <= 1 && residual_trust >= 0 && residual_trust <= 1, "--key-prior-trust",
              "trust levels must be in [0, 1]");
  CheckOption(superpixel_px >= 4 && superpixel_px <= 100, "--superpixel-px", "must be 4 to 100");
  CheckOption(position_weight >= 0, "--position-weight", "must be >= 0");
  CheckOption(appearance_top_k >= 1 && appearance_top_k <= 64, "--appearance-top-k", "must be 1 to 64");
  CheckOption(appearance_temperature > 0, "--appearance-temperature", "must be positive");
  CheckOption(small_region_share >= 0 && small_region_share < 0.5, "--small-region-share", "must be in [0, 0.5)");
  CheckOption(extend_delta_e >= 0 && merge_delta_e >= 0 && auto_merge_delta_e >= 0, "--extend-delta-e",
              "colour thresholds must be >= 0");
  CheckOption(felzenszwalb_k > 0, "--felzenszwalb-k", "must be positive");
}

cv::Mat KeyFrameFromParts(const cv::Mat& input_part_map, double k, cv::Point2d offset, const cv::Mat& view_rgba) {
  CheckInvariant(k > 0 && input_part_map.type() == CV_16U, "KeyFrameFromParts: bad frame or part map");
  // Continuous coordinates (pixel i spans [i, i+1)) to OpenCV's pixel-centre convention.
  const cv::Matx23d forward(k, 0, offset.x + 0.5 * k - 0.5, 0, k, offset.y + 0.5 * k - 0.5);
  cv::Mat labels;
  cv::warpAffine(input_part_map, labels, forward, view_rgba.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  const cv::Mat foreground = Foreground(view_rgba);
  labels.setTo(0, ~foreground);
  FillFromNearest(labels, foreground);
  return labels;
}

namespace {

int SpeckleSize(const cv::Mat& labels) { return std::max(4, int(std::lround(12.0 * labels.total() / (512.0 * 512.0)))); }

}  // namespace

namespace segment_internal {

int MergeDuplicates(FamilySegmentation& family, const SegmentOptions& options) {
  const int n = static_cast<int>(family.parts.size());
  std::vector<std::vector<int64_t>> area(family.labels.size(), std::vector<int64_t>(n + 1, 0));
  for (size_t v = 0; v < family.labels.size(); ++v)
    for (int y = 0; y < family.labels[v].rows; ++y)
      for (int x = 0; x < family.labels[v].cols; ++x) area[v][family.labels[v].at<uint16_t>(y, x)]++;
  // Per view, the border length between every pair of parts (4-neighbours).
  std::vector<std::map<std::pair<int, int>, int64_t>> touching(family.labels.size());
  for (size_t v = 0; v < family.labels.size(); ++v) {
    const cv::Mat& l = family.labels[v];
    for (int y = 0; y < l.rows; ++y)
      for (int x = 0; x < l.cols; ++x) {
        const int a = l.at<uint16_t>(y, x);
        if (!a) continue;
        if (x + 1 < l.cols) {
          const int b = l.at<uint16_t>(y, x + 1);
          if (b && b != a) touching[v][{std::min(a, b), std::max(a, b)}]++;
        }
        if (y + 1 < l.rows) {
          const int b = l.at<uint16_t>(y + 1, x);
          if (b && b != a) touching[v][{std::min(a, b), std::max(a, b)}]++;
        }
      }
  }
  std::vector<int> target(n + 1);
  std::iota(target.begin(), target.end(), 0);
  int merged = 0;
  for (int b = 1; b <= n; ++b) {
    if (family.parts[b - 1].input_label != 0) continue;
    for (int a = 1; a < b; ++a) {
      if (target[a] != a) continue;
      if (DeltaE2000(family.parts[a - 1].color, family.parts[b - 1].color) >= options.merge_delta_e) continue;
      // Two parts of one colour seen apart in a view are two parts (a pair of wheels); seen
      // side by side, sharing a border, they are one surface cut by a depth jump (a tail in
      // front of its own body): only parts of nearly the same colour (half merge_delta_e).
      const bool same_colour = DeltaE2000(family.parts[a - 1].color, family.parts[b - 1].color) < 0.5 * options.merge_delta_e;
      bool together = false;
      for (size_t v = 0; v < area.size() && !together; ++v) {
        const int64_t sliver = std::max<int64_t>(SpeckleSize(family.labels[v]) * 4, 1);
        int64_t area_a = 0, border = 0;
        for (int l = 1; l <= n; ++l)
          if (target[l] == a) {
            area_a += area[v][l];
            const auto it = touching[v].find({std::min(l, b), std::max(l, b)});
            if (it != touching[v].end()) border += it->second;
          }
        const bool both = area_a > sliver && area[v][b] > sliver;
        together = both && !(same_colour && border > 0);
      }
      if (!together) {
        target[b] = a;
        for (size_t v = 0; v < area.size(); ++v) area[v][a] += area[v][b], area[v][b] = 0;
        ++merged;
        break;
      }
    }
  }
  if (merged == 0) return 0;
  // Renumber: surviving parts keep their order.
  std::vector<uint16_t> renumber(n + 1, 0);
  std::vector<FamilyPart> kept;
  for (int l = 1; l <= n; ++l) {
    if (target[l] != l) continue;
    FamilyPart p = family.parts[l - 1];
    p.label = int(kept.size()) + 1;
    renumber[l] = uint16_t(p.label);
    kept.push_back(p);
  }
  for (int l = 1; l <= n; ++l) renumber[l] = renumber[target[l]];
  for (cv::Mat& labels : family.labels)
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x) {
        uint16_t& l = labels.at<uint16_t>(y, x);
        l = renumber[l];
      }
  family.parts = kept;
  return merged;
}

}  // namespace segment_internal

namespace {

// The views as the reads see them: each with its CIELAB, and the depth the read uses (the
// rendered depth; for the hull read, depth carved from the silhouettes, with the tolerances
// widened to a voxel; none for the appearance read). Sets family.read (auto resolved).
struct ReadViews {
  std::vector<SegmentView> views;  // shallow copies of the input views
  SegmentOptions options;          // the read's tolerances
  bool geometric = false;          // a geometric read (on rendered or carved depth)
  double DepthStep(const SegmentView& v) const { return v.depth.empty() ? 0.0 : options.depth_step_px / v.camera.scale(); }
};

ReadViews PrepareReadViews(const std::vector<SegmentView>& input_views, const SegmentOptions& options,
                           FamilySegmentation& family) {
  ReadViews r{input_views, options, false};
  std::vector<SegmentView>& views = r.views;
  for (SegmentView& v : views)
    if (v.lab.empty()) v.lab = LabOverWhite(v.rgba);
  CheckInvariant(!views.empty() && views[0].view.yaw == 0 && views[0].view.pitch == 0,
                 "SegmentFamily: view 0 must be the key view (yaw 0, pitch 0)");
  const bool all_depth = std::all_of(views.begin(), views.end(), [](const SegmentView& v) { return !v.depth.empty(); });
  // Without depth the silhouettes and cameras still give the shape (the hull read); a single
  // view has nothing to carve with.
  family.read = options.read == MemoryRead::kAuto
                    ? (all_depth ? MemoryRead::kGeometric : views.size() > 1 ? MemoryRead::kHull : MemoryRead::kAppearance)
                    : options.read;
  if (family.read == MemoryRead::kGeometric && !all_depth)
    throw InputError("--memory-read geometric: some views have no depth");
  if (family.read == MemoryRead::kHull) {
    // Carve the depth from the silhouettes, then read geometrically with tolerances of a voxel.
    const HullDepth hull = CarveHullDepth(views, options.hull_resolution);
    for (size_t i = 0; i < views.size(); ++i) views[i].depth = hull.depth[i];
    const double voxel_px = 1.5 * hull.voxel_size * views[0].camera.scale();
    r.options.depth_tolerance_px = std::max(options.depth_tolerance_px, voxel_px);
    r.options.depth_step_px = std::max(options.depth_step_px, voxel_px);
    spdlog::info("segment: visual hull of {} voxels ({} on the surface), voxel {:.2f} px", hull.voxels, hull.surface_voxels,
                 hull.voxel_size * views[0].camera.scale());
  }
  if (family.read == MemoryRead::kAppearance)
    for (SegmentView& v : views) v.depth.release();  // colours only, also for the residuals
  r.geometric = family.read == MemoryRead::kGeometric || family.read == MemoryRead::kHull;
  return r;
}

// --segmentation none (and labels reaching here without labels): one region per view, the whole
// foreground.
void OneRegionPerView(const std::vector<SegmentView>& views, const std::vector<FamilyPart>& key_parts,
                      FamilySegmentation& family) {
  family.parts = {FamilyPart{1, 0, key_parts.empty() ? Rgb{} : key_parts[0].color, 0}};
  for (size_t i = 0; i < views.size(); ++i) {
    family.labels[i] = cv::Mat(views[i].rgba.size(), CV_16U, cv::Scalar(0));
    family.labels[i].setTo(1, Foreground(views[i].rgba));
    family.schedule.push_back(int(i));
  }
}

// View 0's labels: the key frame, a part of its mean colour for every key label without one (an
// automatic key frame), and residual discovery over what the key frame leaves unlabelled.
void SeedKeyView(const ReadViews& r, const cv::Mat& key_labels, const SegmentOptions& options,
                 FamilySegmentation& family) {
  const SegmentView& key = r.views[0];
  family.labels[0] = key_labels.clone();
  double max_label = 0;
  cv::minMaxLoc(key_labels, nullptr, &max_label);
  for (int l = int(family.parts.size()) + 1; l <= int(max_label); ++l) {
    const cv::Mat mask = key_labels == l;
    family.parts.push_back({l, 0, cv::countNonZero(mask) ? MeanColor(key.rgba, mask) : Rgb{}, 0});
  }
  DiscoverResiduals(key.rgba, family.labels[0], family.parts, 0, options, nullptr, key.depth, r.DepthStep(key));
}

// --segmentation auto (the paper's ablation): every view segmented on its own; region r (by
// area) takes the id of view 0's r-th part by area.
void SegmentEachViewAlone(const std::vector<SegmentView>& views, const SegmentOptions& options, Progress& progress,
                          FamilySegmentation& family) {
  std::vector<std::pair<int64_t, int>> key_by_area;
  for (const FamilyPart& p : family.parts) key_by_area.push_back({-cv::countNonZero(family.labels[0] == p.label), p.label});
  std::sort(key_by_area.begin(), key_by_area.end());
  std::vector<int> id_of_rank;
  for (const auto& [area, label] : key_by_area) id_of_rank.push_back(label);
  family.schedule.push_back(0);
  for (size_t i = 1; i < views.size(); ++i) {
    const cv::Mat regions = AutoSegment(views[i].rgba, options);
    double max_region = 0;
    cv::minMaxLoc(regions, nullptr, &max_region);
    while (int(id_of_rank.size()) < int(max_region)) {  // more regions than parts: new ids, shared by rank
      FamilyPart part;
      part.label = int(family.parts.size()) + 1;
      part.color = MeanColor(views[i].rgba, regions == int(id_of_rank.size()) + 1);
      part.discovered_in = int(i);
      family.parts.push_back(part);
      id_of_rank.push_back(part.label);
    }
    family.labels[i] = cv::Mat(regions.size(), CV_16U, cv::Scalar(0));
    for (int y = 0; y < regions.rows; ++y)
      for (int x = 0; x < regions.cols; ++x) {
        const int region = regions.at<uint16_t>(y, x);
        if (region) family.labels[i].at<uint16_t>(y, x) = uint16_t(id_of_rank[region - 1]);
      }
    family.schedule.push_back(int(i));
    progress.Tick();
  }
}

// What the processed views hold for later ones: the labels they remember (less the provisional
// pieces) and, for the geometric read, how far each remembered label is trusted: the key view
// fully, a read label by its vote share, the key-view prior's at key_prior_trust, a residual
// decision at residual_trust, so that one guess does not outvote what other views saw.
struct FamilyMemory {
  std::vector<cv::Mat> remembered, trust;
  std::vector<SuperpixelKeys> keys;  // appearance read: every view's keys
};

// The geometric read of target view t (SVG360 §3.2's memory read with depth): votes from its
// memory views and the key view (kept in every memory, as SAM2 keeps its prompted frame), then
// the key-view prior for what no memory view saw. Fills trust[t]; `read_mask` gets the labels
// the read and the prior gave.
cv::Mat GeometricMemoryRead(const ReadViews& r, const std::vector<ViewAngle>& angles, int t, const std::vector<int>& memory,
                            const std::vector<KeyLayer>& key_layers, const SegmentOptions& options, FamilyMemory& m,
                            cv::Mat& read_mask) {
  std::vector<int> voters = memory;
  std::vector<float> weights;
  for (int v : memory) weights.push_back(float(std::exp(-AngularDistanceDeg(angles[t], angles[v]) / options.angle_falloff_deg)));
  if (options.key_view_weight > 0) {
    const auto key = std::find(voters.begin(), voters.end(), 0);
    if (key == voters.end()) {
      voters.push_back(0);
      weights.push_back(float(options.key_view_weight));
    } else {
      weights[key - voters.begin()] = std::max(weights[key - voters.begin()], float(options.key_view_weight));
    }
  }
  std::vector<const SegmentView*> voter_views;
  std::vector<const cv::Mat*> voter_labels, voter_trust;
  for (int v : voters) {
    voter_views.push_back(&r.views[v]);
    voter_labels.push_back(&m.remembered[v]);
    voter_trust.push_back(&m.trust[v]);
  }
  cv::Mat share;
  cv::Mat labels = GeometricRead(r.views[t], voter_views, voter_labels, r.options, &share, weights, voter_trust);
  m.trust[t] = cv::Mat(labels.size(), CV_32F, cv::Scalar(0));
  share.copyTo(m.trust[t], labels != 0);
  const cv::Mat unread = labels == 0;
  if (options.key_projection) KeyProjectionRead(r.views[t], r.views[0], m.remembered[0], key_layers, labels, r.options);
  m.trust[t].setTo(options.key_prior_trust, unread & (labels != 0));
  read_mask = labels.clone();
  return labels;
}

// --segmentation spatial and tracking: every view after the key view in schedule order reads
// its labels from its memory (the nearest processed views within tau, or the views processed
// just before), then speckles go and residual discovery labels the rest.
void PropagateFromMemory(const ReadViews& r, const std::vector<KeyLayer>& key_layers, const SegmentOptions& options,
                         Progress& progress, FamilySegmentation& family) {
  const int n = int(r.views.size());
  std::vector<ViewAngle> angles;
  for (const SegmentView& v : r.views) angles.push_back(v.view);
  if (options.mode == SegmentationMode::kSpatial) {
    family.schedule = SpatialSchedule(angles);
  } else {
    family.schedule.resize(n);
    std::iota(family.schedule.begin(), family.schedule.end(), 0);
  }
  FamilyMemory m;
  // Appearance keys depend only on each view's colours: computed all at once, in parallel.
  m.keys.resize(family.read == MemoryRead::kAppearance ? n : 0);
  tbb::parallel_for(size_t(0), m.keys.size(), [&](size_t v) { m.keys[v] = ComputeSuperpixelKeys(r.views[v].rgba, options); });
  m.remembered.resize(n);
  m.trust.resize(n);
  m.remembered[0] = family.labels[0];
  m.trust[0] = cv::Mat(r.views[0].rgba.size(), CV_32F, cv::Scalar(1));
  std::vector<int> processed = {0};
  for (int step = 1; step < n; ++step) {
    ThrowIfInterrupted();
    const int t = family.schedule[step];
    std::vector<int> memory;
    if (options.mode == SegmentationMode::kSpatial) {
      memory = SelectMemory(angles, processed, t, options.memory_views, options.memory_radius_deg);
    } else {  // tracking: the k views processed just before, whatever their angle
      for (int back = step - 1; back >= 0 && int(memory.size()) < options.memory_views; --back)
        memory.push_back(family.schedule[back]);
    }
    family.memory[t] = memory;
    cv::Mat labels, read_mask;
    if (r.geometric) {
      labels = GeometricMemoryRead(r, angles, t, memory, key_layers, options, m, read_mask);
    } else {
      std::vector<const SegmentView*> memory_views;
      std::vector<const cv::Mat*> memory_labels;
      std::vector<const SuperpixelKeys*> memory_keys;
      for (int v : memory) {
        memory_views.push_back(&r.views[v]);
        memory_labels.push_back(&m.remembered[v]);
        memory_keys.push_back(&m.keys[v]);
      }
      labels = AppearanceRead(r.views[t], m.keys[t], memory_views, memory_keys, memory_labels, options);
    }
    RemoveSpeckles(labels, SpeckleSize(labels));
    cv::Mat provisional;
    DiscoverResiduals(r.views[t].rgba, labels, family.parts, t, options, &provisional, r.views[t].depth, r.DepthStep(r.views[t]));
    if (!m.trust[t].empty()) m.trust[t].setTo(options.residual_trust, labels != read_mask);  // speckles, residuals
    family.labels[t] = labels;
    m.remembered[t] = labels.clone();
    m.remembered[t].setTo(0, provisional);
    processed.push_back(t);
    progress.Tick();
  }
}

}  // namespace

FamilySegmentation SegmentFamily(const std::vector<SegmentView>& input_views, const cv::Mat& key_labels,
                                 const std::vector<FamilyPart>& key_parts, const SegmentOptions& options,
                                 const std::vector<KeyLayer>& key_layers) {
  options.Check();
  FamilySegmentation family;
  family.mode = options.mode;
  family.parts = key_parts;
  const ReadViews r = PrepareReadViews(input_views, options, family);
  const int n = static_cast<int>(r.views.size());
  family.labels.resize(n);
  family.memory.resize(n);
  if (options.mode == SegmentationMode::kNone || options.mode == SegmentationMode::kLabels) {
    // kLabels is resolved by the caller; without labels it is treated as none.
    OneRegionPerView(r.views, key_parts, family);
    return family;
  }
  SeedKeyView(r, key_labels, options, family);
  Progress progress("segment (" + ToString(options.mode) + ", " + ToString(family.read) + "): views", n);
  progress.Tick();
  if (options.mode == SegmentationMode::kAuto) {
    SegmentEachViewAlone(r.views, options, progress, family);
    return family;
  }
  PropagateFromMemory(r, key_layers, options, progress, family);
  family.merged_parts = MergeDuplicates(family, options);
  int discovered = 0;
  for (const FamilyPart& p : family.parts) discovered += p.input_label == 0;
  spdlog::info("segment: {} parts ({} discovered, {} merged as duplicates)", family.parts.size(), discovered,
               family.merged_parts);
  return family;
}

SegmentationScore ScoreSegmentation(const std::vector<cv::Mat>& predicted, const std::vector<cv::Mat>& truth) {
  CheckInvariant(predicted.size() == truth.size(), "ScoreSegmentation: one predicted map per true map");
  // Overlap counts over the whole family, then each predicted id's true id.
  std::map<std::pair<int, int>, int64_t> overlap;
  std::set<int> predicted_ids, true_ids;
  for (size_t v = 0; v < truth.size(); ++v) {
    CheckInvariant(predicted[v].size() == truth[v].size(), "ScoreSegmentation: map sizes differ");
    for (int y = 0; y < truth[v].rows; ++y)
      for (int x = 0; x < truth[v].cols; ++x) {
        const int p = predicted[v].at<uint16_t>(y, x), t = truth[v].at<uint16_t>(y, x);
        if (p) predicted_ids.insert(p);
        if (t) true_ids.insert(t);
        if (p && t) overlap[{p, t}]++;
      }
  }
  std::map<int, std::pair<int64_t, int>> best;  // predicted -> (overlap, true id)
  for (const auto& [pair, count] : overlap) {
    auto& b = best[pair.first];
    if (count > b.first) b = {count, pair.second};
  }
  SegmentationScore score;
  score.predicted_parts = int(predicted_ids.size());
  score.true_parts = int(true_ids.size());
  int64_t correct = 0, foreground = 0;
  std::map<int, std::array<int64_t, 3>> family_counts;
  double iou_sum = 0;
  int iou_views = 0;
  for (size_t v = 0; v < truth.size(); ++v) {
    std::map<int, std::array<int64_t, 3>> counts;  // true id -> (intersection, predicted, true)
    for (int y = 0; y < truth[v].rows; ++y)
      for (int x = 0; x < truth[v].cols; ++x) {
        const int p = predicted[v].at<uint16_t>(y, x), t = truth[v].at<uint16_t>(y, x);
        const auto found = best.find(p);
        const int mapped = p && found != best.end() ? found->second.second : 0;
        if (t) {
          ++foreground;
          counts[t][2]++;
          if (mapped == t) {
            ++correct;
            counts[t][0]++;
          }
        }
        if (mapped) counts[mapped][1]++;
      }
    double sum = 0;
    int parts = 0;
    for (const auto& [id, c] : counts) {
      for (int k = 0; k < 3; ++k) family_counts[id][k] += c[k];
      if (c[2] == 0) continue;  // a part only predicted here counts against the parts it took from
      sum += double(c[0]) / double(c[1] + c[2] - c[0]);
      ++parts;
    }
    if (parts > 0) {
      iou_sum += sum / parts;
      ++iou_views;
    }
  }
  score.mean_view_iou = iou_views ? iou_sum / iou_views : 1.0;
  double part_sum = 0;
  int part_count = 0;
  for (const auto& [id, c] : family_counts) {
    if (c[2] == 0) continue;
    const double iou = double(c[0]) / double(c[1] + c[2] - c[0]);
    part_sum += iou;
    ++part_count;
    score.parts.push_back({id, iou, c[2]});
  }
  score.mean_iou = part_count ? part_sum / part_count : 1.0;
  score.label_consistency = foreground ? double(correct) / double(foreground) : 1.0;
  return score;
}

}  // namespace svg360
