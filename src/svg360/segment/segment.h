// Cross-view part propagation (SVG360 §3.2, "Spatial SAM2", without neural weights): give the
// same part the same id in every view of a family whose views carry no part ids (an imported
// asset, a folder of renders), before each view is vectorized.
//
// The paper's method, stage by stage:
//   key frame     view 0, aligned with the input SVG: its masks are the input's own parts
//                 (KeyFrameFromParts), or an automatic colour segmentation (AutoSegment);
//   schedule      spatially sequential: nearest unvisited view on the sphere, then 2-opt
//                 (SpatialSchedule, eq. 1-2);
//   memory        the k nearest processed views within tau degrees (SelectMemory);
//   memory read   geometric (depth + cameras: back-project, project, occlusion test, vote) or
//                 by appearance (superpixel keys, softmax affinity over the top matches);
//   residual      newly visible foreground: small pieces join a neighbour, large ones extend a
//                 bordering part of close colour or become new parts (DiscoverResiduals).
// The ablations the paper compares against: `tracking` (memory = previous views in grid order,
// SAM2's temporal tracking), `auto` (every view segmented on its own) and `none`.
// This header is what other stages use; the steps' own interfaces are in segment_internal.h.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/camera/camera.h"
#include "svg360/color/color.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

enum class SegmentationMode {
  kLabels,    // the part ids rendered with the asset (needs a labelled asset)
  kSpatial,   // the paper's method
  kTracking,  // memory = the previous views in grid order
  kAuto,      // every view segmented on its own, ids matched by order only
  kNone,      // no parts: one region per view, traced by colour only
};
inline constexpr EnumNames<SegmentationMode, 5> kSegmentationModeNames{{{SegmentationMode::kLabels, "labels"}, {SegmentationMode::kSpatial, "spatial"}, {SegmentationMode::kTracking, "tracking"}, {SegmentationMode::kAuto, "auto"}, {SegmentationMode::kNone, "none"}}};
inline std::string ToString(SegmentationMode value) { return NameOf(kSegmentationModeNames, value); }

enum class MemoryRead {
  kAuto,        // geometric when every view has depth, else hull
  kGeometric,   // back-projection with depth and cameras
  kAppearance,  // superpixel keys only (what a folder of views without depth allows)
  kHull,        // the geometric read on depth carved from the silhouettes and cameras alone
                // (CarveHullDepth): for views without depth; any depth given is not used
};
inline constexpr EnumNames<MemoryRead, 4> kMemoryReadNames{{{MemoryRead::kAuto, "auto"}, {MemoryRead::kGeometric, "geometric"}, {MemoryRead::kAppearance, "appearance"}, {MemoryRead::kHull, "hull"}}};
inline std::string ToString(MemoryRead value) { return NameOf(kMemoryReadNames, value); }

struct SegmentOptions {
  SegmentationMode mode = SegmentationMode::kLabels;
  MemoryRead read = MemoryRead::kAuto;
  // Memory views per target view (paper: k = 6) and the angular radius they are drawn from
  // (paper: tau = 75 deg). With none processed inside tau, the nearest processed view is used.
  int memory_views = 6;
  double memory_radius_deg = 75;
  // Votes fall with angular distance: weight = exp(-d / angle_falloff_deg). Default 30.
  double angle_falloff_deg = 30;
  // Geometric read: a memory view sees the same surface when its depth is within this many
  // pixels (in object units: / camera scale) of the projected depth. Default 1.5.
  double depth_tolerance_px = 1.5;
  // Residual discovery with depth: neighbouring pixels whose depths differ by more than this
  // many pixels (in object units: / camera scale) lie on different surfaces (default 1.5).
  double depth_step_px = 1.5;
  // Geometric read: a memory pixel votes only when its colour is within this CIELAB distance
  // (Euclidean) of the target pixel's; the same surface point keeps its colour across views, so
  // a larger difference means the target shows something the memory did not (default 15).
  double color_tolerance = 15;
  // Geometric read, the key-view prior: a pixel no memory view sees (the newly visible back of
  // a part) takes the key frame's label where it projects into view 0 through the object, when
  // their colours agree within color_tolerance. The drawing is the only observed view and the
  // lift's back mirrors its front (default on).
  bool key_projection = true;
  // Geometric read: the key view votes in every target's memory with at least this weight (the
  // angular weights are exp(-d / angle_falloff_deg) <= 1; default 1: as much as a view at the
  // target's own angle). 0 = only when the selector picks it.
  double key_view_weight = 1;
  // Geometric read: how much a remembered label's vote counts, by how it was decided: a label the
  // read gave counts its vote share; one the key-view prior gave, key_prior_trust (default 0.8);
  // one residual discovery or speckle removal gave, residual_trust (default 0.1). The key view's
  // labels count 1.
  double key_prior_trust = 0.8;
  double residual_trust = 0.1;
  // Hull read: voxels per side of the carved grid (default 256: ~2 px voxels at 512 px views).
  // Its depth is good to about a voxel, so the depth tolerance and step are at least 1.5 voxels.
  int hull_resolution = 256;
  // A pixel's label is confident when the winning label has this share of the votes (default 0.5).
  double min_vote_share = 0.5;
  // Appearance read: SLICO superpixel side in pixels at 512 px (scaled with the view; default 10),
  // weight of normalised position against CIELAB in the key (default 60: a shift of the whole
  // silhouette's extent weighs as much as 60 units of Lab), and the top-k matches read (default 8).
  int superpixel_px = 10;
  double position_weight = 60;
  int appearance_top_k = 8;
  // Softmax temperature of the appearance affinity, in Lab units squared (default 100).
  double appearance_temperature = 100;
  // Residual discovery: regions smaller than this share of the view's foreground join the
  // neighbour with the longest shared border (default 0.002); larger ones extend the bordering
  // part whose colour is within extend_delta_e (CIEDE2000, default 12), else become new parts.
  double small_region_share = 0.002;
  double extend_delta_e = 12;
  // Final pass: a discovered part closer than this in colour to an earlier part (input or
  // discovered) that never shares a view with it, beyond a sliver each, is that part (default 8).
  double merge_delta_e = 8;
  // Key-frame automatic segmentation (Felzenszwalb's graph segmentation, then merging of
  // adjacent regions closer than auto_merge_delta_e): scale parameter k (default 300) and the
  // colour distance for merging (default 10).
  double felzenszwalb_k = 300;
  double auto_merge_delta_e = 10;

  void Check() const;
};

// What the segmenter may see of a view: colours, optional depth and the camera — never part ids.
struct SegmentView {
  ViewAngle view;
  Camera camera{{}, 1, 1, 0, 0};
  cv::Mat rgba;   // CV_8UC4 straight alpha
  cv::Mat depth;  // CV_32FC1, +inf = background (Camera::Project's depth); empty = unknown
  cv::Mat lab;    // CV_32FC3 CIELAB over white (LabOverWhite); computed when empty
};

// One part of the family's part table: the input's parts first (their labels 1..N), then the
// parts residual discovery found.
struct FamilyPart {
  int label = 0;             // 1-based
  int input_label = 0;       // the input part it is (0 = discovered)
  Rgb color;                 // input colour, or the mean colour where it was discovered
  int discovered_in = -1;    // view index where it was found (-1 = from the input)
};

struct FamilySegmentation {
  SegmentationMode mode = SegmentationMode::kLabels;
  MemoryRead read = MemoryRead::kGeometric;
  std::vector<cv::Mat> labels;          // per view, CV_16UC1, 0 = background
  std::vector<FamilyPart> parts;        // label i + 1 = parts[i]
  std::vector<int> schedule;            // order the views were processed in
  std::vector<std::vector<int>> memory; // per view: the views it read its labels from
  int merged_parts = 0;                 // discovered parts merged by the final pass
};

// The foreground a view's labels must cover: alpha > 0.
cv::Mat Foreground(const cv::Mat& rgba);
// Gives every foreground pixel of `labels` (CV_16U) that has label 0 the label of the nearest
// labelled pixel.
void FillFromNearest(cv::Mat& labels, const cv::Mat& foreground);

// ---- schedule ----

// Sum of angular distances (degrees) between consecutive views of `order`.
double TourLengthDeg(const std::vector<ViewAngle>& views, const std::vector<int>& order);

// ---- key frame ----

// View 0's labels from the input's part map (input raster pixels), given the affine map
// view pixel = offset + k * input pixel; foreground pixels the map leaves empty take the nearest
// labelled pixel.
cv::Mat KeyFrameFromParts(const cv::Mat& input_part_map, double k, cv::Point2d offset, const cv::Mat& view_rgba);
// Automatic colour segmentation of one view (labels 1..R, largest region first): Felzenszwalb
// regions on the foreground, adjacent regions merged below options.auto_merge_delta_e, tiny
// regions joined to a neighbour, morphological closing, and non-maximum suppression of masks
// that overlap heavily after closing.
cv::Mat AutoSegment(const cv::Mat& rgba, const SegmentOptions& options);

// ---- the input's layers in view 0 (for the key-view prior) ----

// The input's layers as view 0 sees them: each part's own layer (also where later parts hide
// it), warped into view 0's pixels. Seen through the object, they tell which parts lie under the
// one the key view shows, and in which order.
struct KeyLayer {
  int label = 0;  // the part (1-based)
  // The body it is painted on: a part lying at least `decal_inside` inside one earlier part is a
  // decal of that part's host (as the lift decides, inflate.h); a body is its own host.
  int host = 0;
  cv::Rect roi;   // in view 0 pixels
  cv::Mat rgba;   // roi-sized straight RGBA
};
// `layers`: (roi in input pixels, roi-sized RGBA) per part in paint order, part i + 1; view pixel
// = offset + k * input pixel, as KeyFrameFromParts.
std::vector<KeyLayer> KeyLayersFromInput(const std::vector<std::pair<cv::Rect, cv::Mat>>& layers, double k,
                                         cv::Point2d offset, cv::Size view_size, double decal_inside = 0.95);

// ---- the family ----

// Segments every view. `key_labels`: view 0's labels (KeyFrameFromParts or AutoSegment),
// `key_parts`: the part table they index. views[0] must be the key view (yaw 0, pitch 0).
// `key_layers` (optional, KeyLayersFromInput): the input's layer stack for the key-view prior.
FamilySegmentation SegmentFamily(const std::vector<SegmentView>& views, const cv::Mat& key_labels,
                                 const std::vector<FamilyPart>& key_parts, const SegmentOptions& options,
                                 const std::vector<KeyLayer>& key_layers = {});

// ---- measured against ground truth ----

struct SegmentationScore {
  double mean_iou = 0;           // per true part: IoU summed over the family (sum of intersections /
                                 // sum of unions), then the mean over parts (standard mIoU)
  double mean_view_iou = 0;      // stricter: per view the mean IoU over the true parts present
                                 // (slivers count as much as whole parts), then the mean over views
  double label_consistency = 0;  // share of foreground pixels whose id is the true id under one
                                 // global id assignment for the whole family
  int predicted_parts = 0, true_parts = 0;
  // Per true part (by id): its family IoU and its pixels over the family, for finding which
  // parts a mode loses.
  struct Part {
    int id = 0;
    double iou = 0;
    int64_t pixels = 0;
  };
  std::vector<Part> parts;
};
// `predicted` and `truth`: per view label maps of the same sizes. The global assignment maps each
// predicted id to the true id it overlaps most over the whole family.
SegmentationScore ScoreSegmentation(const std::vector<cv::Mat>& predicted, const std::vector<cv::Mat>& truth);

}  // namespace svg360
