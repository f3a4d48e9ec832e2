#include "svg360/segment/segment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "svg360/lift/inflate/inflate.h"
#include "svg360/segment/segment_internal.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

// ---- schedule ----

double BruteForceShortest(const std::vector<ViewAngle>& views) {
  std::vector<int> rest(views.size() - 1);
  std::iota(rest.begin(), rest.end(), 1);
  double best = 1e300;
  do {
    std::vector<int> order = {0};
    order.insert(order.end(), rest.begin(), rest.end());
    best = std::min(best, TourLengthDeg(views, order));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

bool IsPermutationFromZero(const std::vector<int>& order, size_t n) {
  if (order.size() != n || order[0] != 0) return false;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < n; ++i)
    if (sorted[i] != int(i)) return false;
  return true;
}

TEST(Schedule, NeverLongerThanNearestNeighbourOnManyGrids) {
  for (const std::string spec : {"default", "yaw=0:360:30,pitch=-30:30:30", "yaw=0:360:45,pitch=-60:60:30",
                                 "0/0;170/0;10/0;180/10;90/80;270/-80;45/0", "yaw=0:360:10,pitch=0"}) {
    const std::vector<ViewAngle> views = ParseGrid(spec);
    const std::vector<int> nn = NearestNeighbourSchedule(views), spatial = SpatialSchedule(views);
    ASSERT_TRUE(IsPermutationFromZero(spatial, views.size())) << spec;
    EXPECT_LE(TourLengthDeg(views, spatial), TourLengthDeg(views, nn) + 1e-9) << spec;
  }
}

TEST(Schedule, CloseToTheOptimumOnGridsSmallEnoughToBruteForce) {
  // Grids of 8 views (7! = 5040 orders). Nearest neighbour alone is fooled by the zig-zag one.
  double worst = 1;
  for (const std::string spec : {"0/0;30/0;60/0;200/0;230/0;260/0;130/40;130/-40",
                                 "0/0;15/0;-15/0;90/0;180/0;270/0;0/90;0/-90",
                                 "0/0;40/0;20/30;60/30;80/0;100/30;120/0;140/30"}) {
    const std::vector<ViewAngle> views = ParseGrid(spec);
    const double optimum = BruteForceShortest(views);
    const double spatial = TourLengthDeg(views, SpatialSchedule(views));
    EXPECT_LE(spatial, 1.1 * optimum) << spec << ": " << spatial << " vs optimum " << optimum;
    worst = std::max(worst, spatial / optimum);
  }
  RecordProperty("worst_ratio_to_optimum", std::to_string(worst));
  std::printf("schedule: worst tour / optimum over the brute-forced grids = %.4f\n", worst);
}

TEST(Schedule, DefaultGridVisitsNeighboursFirst) {
  const std::vector<ViewAngle> views = DefaultGrid();
  const std::vector<int> order = SpatialSchedule(views);
  ASSERT_TRUE(IsPermutationFromZero(order, views.size()));
  // Every step of the schedule is short: no jump across the sphere.
  int long_steps = 0;
  for (size_t i = 1; i < order.size(); ++i) long_steps += AngularDistanceDeg(views[order[i - 1]], views[order[i]]) > 46;
  EXPECT_LE(long_steps, 1);
}

// ---- memory selector ----

TEST(Memory, View47RemembersItsRingNeighbours) {
  const std::vector<ViewAngle> views = DefaultGrid();  // view 47 = yaw 345, pitch 45
  std::vector<int> all;
  for (int i = 0; i < int(views.size()); ++i) all.push_back(i);
  // Pitch-45 ring neighbours 15 deg of yaw apart are 10.6 deg apart on the sphere, 30 deg -> 21.1,
  // 45 deg -> 31.4; the pitch-0 view below (345, 0) and the top are 45 deg away.
  EXPECT_EQ(SelectMemory(views, all, 47, 6, 75), (std::vector<int>{24, 46, 25, 45, 26, 44}));
  // Only the key frame processed: it is 46.9 deg away, inside tau.
  EXPECT_EQ(SelectMemory(views, {0}, 47, 6, 75), (std::vector<int>{0}));
  // Nothing inside tau: the nearest processed view.
  EXPECT_EQ(SelectMemory(views, {0, 1}, 12, 6, 75), (std::vector<int>{1}));
  // tau limits the count.
  EXPECT_EQ(SelectMemory(views, all, 47, 6, 15), (std::vector<int>{24, 46}));
}

// ---- geometric read and the occlusion test ----

SegmentView FlatView(double yaw, int size, float depth_value) {
  SegmentView v;
  v.view = {yaw, 0};
  v.camera = Camera(v.view, size, size, size / 2.0, size / 2.0);
  v.rgba = cv::Mat(size, size, CV_8UC4, cv::Scalar(200, 50, 50, 255));
  v.depth = cv::Mat(size, size, CV_32F, cv::Scalar(depth_value));
  return v;
}

TEST(GeometricRead, CopiesLabelsOfTheSameSurfaceAndRejectsOccludedOnes) {
  const int size = 64;
  // Memory: the plane z = 0 seen from the front, left half label 3, right half label 5.
  SegmentView memory = FlatView(0, size, 0.f);
  cv::Mat memory_labels(size, size, CV_16U, cv::Scalar(3));
  memory_labels(cv::Rect(size / 2, 0, size / 2, size)).setTo(5);
  // Target: the same plane from yaw 30. Its depth is that of the plane along each ray.
  SegmentView target = FlatView(30, size, 0.f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      // Ray through pixel centre: p = axes * (qx, qy, -d); on the plane p.z = 0.
      const Eigen::Matrix3d& a = target.camera.axes();
      const double qx = (x + 0.5 - size / 2.0) / size, qy = (size / 2.0 - y - 0.5) / size;
      target.depth.at<float>(y, x) = float((a(2, 0) * qx + a(2, 1) * qy) / a(2, 2));
    }
  SegmentOptions options;
  cv::Mat confidence;
  const cv::Mat labels = GeometricRead(target, {&memory}, {&memory_labels}, options, &confidence);
  // Every target pixel lands on the plane where the memory shows it: labels by the side of x = 0.
  int wrong = 0, unlabelled = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Eigen::Vector3d p = target.camera.Unproject(x + 0.5, y + 0.5, target.depth.at<float>(y, x));
      const Eigen::Vector3d q = memory.camera.Project(p);
      if (q.x() < 1 || q.x() > size - 1 || std::abs(q.x() - size / 2) < 1.5) continue;  // borders
      const int want = q.x() < size / 2 ? 3 : 5;
      const int got = labels.at<uint16_t>(y, x);
      unlabelled += got == 0;
      wrong += got != 0 && got != want;
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(unlabelled, 0);

  // An occluder: the memory view saw a surface 0.2 units closer (label 7) over its top half,
  // so the target's plane is hidden there and must not take label 7.
  memory.depth(cv::Rect(0, 0, size, size / 2)).setTo(-0.2f);
  memory_labels(cv::Rect(0, 0, size, size / 2)).setTo(7);
  const cv::Mat occluded = GeometricRead(target, {&memory}, {&memory_labels}, options);
  EXPECT_EQ(cv::countNonZero(occluded == 7), 0);
  EXPECT_GT(cv::countNonZero(occluded(cv::Rect(0, size / 2 + 2, size, size / 2 - 2)) != 0), size * 20);
}

// The key-view prior on a drawing of a red body (label 1, left three quarters), a red fin (label
// 2) straddling the body's right edge, painted after it, and a blue decal (label 3) inside the
// body. Seen from behind, the back takes the body where body and fin overlap (the first painted
// body meets a ray from behind first), the fin where only the fin lies, the decal where it is
// mirrored; the front seen from an angle takes what view 0 shows.
TEST(KeyProjection, HiddenSurfacesMeetTheLayerStackFromTheirSide) {
  const int size = 64;
  const cv::Scalar red(200, 50, 50, 255), blue(40, 60, 220, 255);
  const cv::Rect body(0, 0, 48, size), fin(40, 20, 16, 16), decal(8, 8, 12, 12);
  SegmentView key = FlatView(0, size, 0.f);
  key.rgba.setTo(red);
  key.rgba(decal).setTo(blue);
  cv::Mat key_labels(size, size, CV_16U, cv::Scalar(0));
  key_labels(body).setTo(1);
  key_labels(fin).setTo(2);
  key_labels(decal).setTo(3);
  auto layer = [&](const cv::Rect& r, const cv::Scalar& c) { return std::make_pair(r, cv::Mat(r.size(), CV_8UC4, c)); };
  const std::vector<KeyLayer> layers =
      KeyLayersFromInput({layer(body, red), layer(fin, red), layer(decal, blue)}, 1.0, {0, 0}, key.rgba.size());
  ASSERT_EQ(layers.size(), 3u);
  EXPECT_EQ(layers[0].host, 1);
  EXPECT_EQ(layers[1].host, 2);  // half outside the body: a body of its own
  EXPECT_EQ(layers[2].host, 1);  // inside the body: a decal on it
  // Where each point of the drawing's plane lies in view 0, and what it should be called.
  auto region = [&](const Eigen::Vector3d& p, bool from_behind) {
    const Eigen::Vector3d q = key.camera.Project(p);
    const cv::Point at(int(std::floor(q.x())), int(std::floor(q.y())));
    if (decal.contains(at)) return 3;
    if (from_behind && body.contains(at)) return 1;
    if (fin.contains(at)) return 2;
    return body.contains(at) ? 1 : 0;
  };
  // A view of the plane z = z0 from `yaw`: depth along each ray, colour of the region it shows.
  auto plane_view = [&](double yaw, double z0, bool from_behind) {
    SegmentView v = FlatView(yaw, size, 0.f);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Eigen::Vector3d p0 = v.camera.Unproject(x + 0.5, y + 0.5, 0), p1 = v.camera.Unproject(x + 0.5, y + 0.5, 1);
        const double d = (z0 - p0.z()) / (p1.z() - p0.z());
        v.depth.at<float>(y, x) = float(d);
        const int r = region(v.camera.Unproject(x + 0.5, y + 0.5, d), from_behind);
        if (r == 0) {
          v.depth.at<float>(y, x) = INFINITY;
          v.rgba.at<cv::Vec4b>(y, x) = {0, 0, 0, 0};
        } else if (r == 3) {
          v.rgba.at<cv::Vec4b>(y, x) = {40, 60, 220, 255};
        }
      }
    return v;
  };
  SegmentOptions options;
  auto check = [&](const SegmentView& target, bool from_behind) {
    cv::Mat labels(size, size, CV_16U, cv::Scalar(0));
    const int labelled = KeyProjectionRead(target, key, key_labels, layers, labels, options);
    int wrong = 0, missing = 0, inside = 0;
    for (int y = 1; y < size - 1; ++y)
      for (int x = 1; x < size - 1; ++x) {
        if (!std::isfinite(target.depth.at<float>(y, x))) continue;
        const Eigen::Vector3d p = target.camera.Unproject(x + 0.5, y + 0.5, target.depth.at<float>(y, x));
        // Skip pixels within a pixel of a region border (their centres may fall either side).
        bool border = false;
        for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)})
          border |= region(target.camera.Unproject(x + 0.5 + d.x, y + 0.5 + d.y, target.depth.at<float>(y, x)), from_behind) !=
                    region(p, from_behind);
        if (border) continue;
        ++inside;
        const int got = labels.at<uint16_t>(y, x);
        missing += got == 0;
        wrong += got != 0 && got != region(p, from_behind);
      }
    EXPECT_GT(inside, size * size / 2);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(missing, 0);
    EXPECT_GE(labelled, inside);
  };
  check(plane_view(180, -0.2, true), true);   // the back, 0.2 behind the drawing's plane
  check(plane_view(30, 0.0, false), false);   // the front itself, from an angle: what view 0 shows
  // Pixels the read already labelled are left alone.
  const SegmentView back = plane_view(180, -0.2, true);
  cv::Mat labels(size, size, CV_16U, cv::Scalar(9));
  EXPECT_EQ(KeyProjectionRead(back, key, key_labels, layers, labels, options), 0);
  EXPECT_EQ(cv::countNonZero(labels != 9), 0);
}

// ---- depth from silhouettes ----

// A sphere seen by a turntable (yaw every 30 degrees) plus top and bottom: the carved hull's
// depth must be the sphere's within two voxels and the polygonal hull's bulge (the circles'
// envelope from 12 directions is at most r (1 / cos 15 deg - 1) = 3.5 % r outside the sphere).
TEST(Hull, CarvedDepthOfASphereMatchesItsSurface) {
  const int size = 96;
  const double r = 0.35;
  std::vector<SegmentView> views;
  std::vector<ViewAngle> angles;
  for (int yaw = 0; yaw < 360; yaw += 30) angles.push_back({double(yaw), 0});
  angles.push_back({0, 90});
  angles.push_back({0, -90});
  for (const ViewAngle& a : angles) {
    SegmentView v;
    v.view = a;
    v.camera = Camera(a, size, size, size / 2.0, size / 2.0);
    v.rgba = cv::Mat(size, size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)
        if (std::hypot(x + 0.5 - size / 2.0, y + 0.5 - size / 2.0) <= r * size) v.rgba.at<cv::Vec4b>(y, x) = {90, 90, 200, 255};
    views.push_back(v);
  }
  const HullDepth hull = CarveHullDepth(views, 64);
  ASSERT_EQ(hull.depth.size(), views.size());
  EXPECT_GT(hull.voxel_size, 0);
  // The hull's volume is at least the sphere's and not much more.
  const double sphere_voxels = 4.0 / 3.0 * M_PI * std::pow(r / hull.voxel_size, 3);
  EXPECT_GT(hull.voxels, 0.95 * sphere_voxels);
  EXPECT_LT(hull.voxels, 1.25 * sphere_voxels);
  for (size_t i : {size_t(0), size_t(3), size_t(12)}) {  // front, yaw 90, top
    const SegmentView& v = views[i];
    double worst = 0;
    int checked = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const double rho = std::hypot(x + 0.5 - size / 2.0, y + 0.5 - size / 2.0) / size;
        const float d = hull.depth[i].at<float>(y, x);
        if (v.rgba.at<cv::Vec4b>(y, x)[3] == 0) {
          EXPECT_FALSE(std::isfinite(d));
          continue;
        }
        if (rho > 0.8 * r) continue;
        // The sphere's front along this pixel's ray: the smaller root of |p0 + d dir| = r.
        const Eigen::Vector3d p0 = v.camera.Unproject(x + 0.5, y + 0.5, 0), dir = v.camera.Unproject(x + 0.5, y + 0.5, 1) - p0;
        const double a = dir.squaredNorm(), b = 2 * p0.dot(dir), c = p0.squaredNorm() - r * r;
        const double front = (-b - std::sqrt(b * b - 4 * a * c)) / (2 * a);
        worst = std::max(worst, std::abs(double(d) - front));
        ++checked;
      }
    EXPECT_GT(checked, 100);
    EXPECT_LE(worst, 2 * hull.voxel_size + 0.035 * r) << "view " << i;
  }
}

// ---- residual discovery ----

TEST(Residuals, NewRegionsExtendCloseColoursOrBecomeParts) {
  const int size = 100;
  cv::Mat rgba(size, size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba(cv::Rect(10, 10, 40, 80)).setTo(cv::Scalar(220, 30, 30, 255));  // red, labelled
  rgba(cv::Rect(50, 10, 10, 80)).setTo(cv::Scalar(214, 36, 32, 255));  // newly visible red side
  rgba(cv::Rect(60, 10, 30, 80)).setTo(cv::Scalar(30, 60, 220, 255));  // newly visible blue part
  rgba(cv::Rect(90, 40, 1, 2)).setTo(cv::Scalar(30, 200, 30, 255));    // a 2-pixel green sliver
  cv::Mat labels(size, size, CV_16U, cv::Scalar(0));
  labels(cv::Rect(10, 10, 40, 80)).setTo(1);
  std::vector<FamilyPart> parts = {{1, 1, Rgb{220, 30, 30}, -1}};
  DiscoverResiduals(rgba, labels, parts, 4, SegmentOptions{});
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[1].label, 2);
  EXPECT_EQ(parts[1].discovered_in, 4);
  EXPECT_LT(DeltaE2000(parts[1].color, Rgb{30, 60, 220}), 1.0);
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(50, 10, 10, 80)) == 1), 800);  // extended
  EXPECT_EQ(cv::countNonZero(labels(cv::Rect(60, 10, 30, 80)) == 2), 2400);  // new part
  EXPECT_EQ(labels.at<uint16_t>(40, 90), 2);  // the sliver joined its only neighbour
  EXPECT_EQ(cv::countNonZero((labels == 0) & Foreground(rgba)), 0);
}

TEST(Residuals, DuplicatePartsMergeWhenSeenApartOrTouching) {
  // Input part 1 (blue) and three discovered parts: 2 blue, touching 1 in the view both show
  // (a tail in front of its body); 3 blue, seen apart from 1 in a view both show (a second
  // wheel); 4 blue, never in a view with 1.
  FamilySegmentation family;
  family.parts = {{1, 1, {60, 110, 220}, -1}, {2, 0, {61, 111, 221}, 1}, {3, 0, {60, 110, 222}, 1}, {4, 0, {60, 111, 220}, 2}};
  cv::Mat a(64, 64, CV_16U, cv::Scalar(0)), b(64, 64, CV_16U, cv::Scalar(0));
  a(cv::Rect(0, 0, 30, 64)).setTo(1);
  a(cv::Rect(30, 0, 10, 20)).setTo(2);   // touches part 1
  a(cv::Rect(50, 40, 10, 20)).setTo(3);  // 10 px away from part 1
  b(cv::Rect(10, 10, 30, 30)).setTo(4);
  family.labels = {a, b};
  EXPECT_EQ(segment_internal::MergeDuplicates(family, SegmentOptions{}), 2);
  ASSERT_EQ(family.parts.size(), 2u);
  EXPECT_EQ(family.labels[0].at<uint16_t>(5, 35), 1);   // the touching one joined part 1
  EXPECT_EQ(family.labels[0].at<uint16_t>(50, 55), 2);  // the one seen apart stays a part
  EXPECT_EQ(family.labels[1].at<uint16_t>(20, 20), 1);  // never seen together: one part
}

TEST(Residuals, SpecklesJoinTheirSurroundings) {
  cv::Mat labels(50, 50, CV_16U, cv::Scalar(1));
  labels(cv::Rect(20, 20, 2, 2)).setTo(2);
  labels(cv::Rect(0, 0, 25, 50)).setTo(3);
  labels(cv::Rect(30, 30, 2, 2)).setTo(3);
  RemoveSpeckles(labels, 8);
  EXPECT_EQ(labels.at<uint16_t>(20, 21), 3);  // the 2x2 of label 2 sat on the 3|1 border... mostly in 3
  EXPECT_EQ(labels.at<uint16_t>(30, 30), 1);
  EXPECT_EQ(cv::countNonZero(labels == 2), 0);
}

// ---- key frame and automatic segmentation ----

TEST(KeyFrame, PartMapIsResampledIntoTheViewFrame) {
  cv::Mat part_map(100, 100, CV_16U, cv::Scalar(0));
  part_map(cv::Rect(20, 20, 40, 40)).setTo(1);
  part_map(cv::Rect(60, 20, 20, 40)).setTo(2);
  cv::Mat view(100, 100, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  // Half scale, centred: view = 25 + 0.5 * input.
  view(cv::Rect(35, 35, 30, 20)).setTo(cv::Scalar(9, 9, 9, 255));
  const cv::Mat key = KeyFrameFromParts(part_map, 0.5, {25, 25}, view);
  EXPECT_EQ(key.at<uint16_t>(40, 40), 1);
  EXPECT_EQ(key.at<uint16_t>(40, 60), 2);
  EXPECT_EQ(key.at<uint16_t>(10, 10), 0);  // background stays background
  EXPECT_EQ(cv::countNonZero(key == 1), 20 * 20);
  EXPECT_EQ(cv::countNonZero(key == 2), 10 * 20);
}

TEST(AutoSegment, FindsTheColourRegionsAndMergesNearDuplicates) {
  cv::Mat rgba(120, 120, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba(cv::Rect(10, 10, 100, 100)).setTo(cv::Scalar(240, 200, 40, 255));
  rgba(cv::Rect(10, 10, 50, 100)).setTo(cv::Scalar(238, 202, 42, 255));  // a near-identical half
  rgba(cv::Rect(40, 40, 30, 30)).setTo(cv::Scalar(20, 20, 160, 255));
  const cv::Mat labels = AutoSegment(rgba, SegmentOptions{});
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  EXPECT_EQ(max_label, 2);  // yellow (both halves) and blue
  EXPECT_EQ(labels.at<uint16_t>(20, 20), 1);  // largest first
  EXPECT_EQ(labels.at<uint16_t>(20, 100), 1);
  EXPECT_EQ(labels.at<uint16_t>(55, 55), 2);
  EXPECT_EQ(labels.at<uint16_t>(0, 0), 0);
}

// ---- scoring ----

TEST(Score, PerfectUpToRenamingAndPenalisesSwaps) {
  cv::Mat truth(10, 10, CV_16U, cv::Scalar(0));
  truth(cv::Rect(0, 0, 5, 10)).setTo(1);
  truth(cv::Rect(5, 0, 5, 10)).setTo(2);
  cv::Mat renamed = truth.clone();
  renamed.setTo(7, truth == 1);
  renamed.setTo(9, truth == 2);
  SegmentationScore s = ScoreSegmentation({renamed, renamed}, {truth, truth});
  EXPECT_DOUBLE_EQ(s.mean_iou, 1.0);
  EXPECT_DOUBLE_EQ(s.mean_view_iou, 1.0);
  EXPECT_DOUBLE_EQ(s.label_consistency, 1.0);
  // The second view swaps the ids: one global assignment can satisfy only one of the views.
  cv::Mat swapped = truth.clone();
  swapped.setTo(9, truth == 1);
  swapped.setTo(7, truth == 2);
  s = ScoreSegmentation({renamed, swapped}, {truth, truth});
  EXPECT_DOUBLE_EQ(s.label_consistency, 0.5);
  EXPECT_LE(s.mean_iou, 0.5);
  EXPECT_LE(s.mean_view_iou, 0.5);
}

// ---- whole families against the asset's own part ids ----

struct Family {
  std::vector<SegmentView> views;
  std::vector<cv::Mat> truth;
  cv::Mat key;
  std::vector<FamilyPart> key_parts;
};

Family RenderFamily(const std::filesystem::path& svg, int size) {
  InputOptions input;
  input.size = size;
  const Drawing drawing = LoadDrawing(svg, input);
  Asset3D asset = InflateDrawing(drawing, InflateOptions{});
  FitFrame(asset, FrameMode::kFit);
  Family f;
  RenderOptions render;
  render.keep_samples = false;
  const std::vector<ViewAngle> grid = DefaultGrid();
  const std::vector<ViewRender> renders = RenderViews(asset, grid, render);
  for (size_t i = 0; i < grid.size(); ++i) {
    SegmentView v;
    v.view = grid[i];
    v.camera = CameraFor(asset, grid[i]);
    v.rgba = renders[i].rgba;
    v.depth = renders[i].depth;
    f.views.push_back(v);
    f.truth.push_back(renders[i].labels);
  }
  const double k = asset.scale / asset.size;
  f.key = KeyFrameFromParts(drawing.part_map, k,
                            {asset.center.x() - k * asset.input_center.x(), asset.center.y() - k * asset.input_center.y()},
                            renders[0].rgba);
  for (const Part& p : drawing.parts) f.key_parts.push_back({p.label, p.label, p.color, -1});
  return f;
}

SegmentationScore Propagate(const Family& f, SegmentationMode mode, MemoryRead read) {
  SegmentOptions options;
  options.mode = mode;
  options.read = read;
  const FamilySegmentation s = SegmentFamily(f.views, f.key, f.key_parts, options);
  for (size_t i = 0; i < s.labels.size(); ++i)
    EXPECT_EQ(cv::countNonZero(Foreground(f.views[i].rgba) & (s.labels[i] == 0)), 0) << "view " << i << " has holes";
  return ScoreSegmentation(s.labels, f.truth);
}

TEST(Family, KeyFrameMatchesTheRenderedPartIds) {
  const Family f = RenderFamily(testing::SourceDir() / "examples/dolphin.svg", 256);
  const SegmentationScore s = ScoreSegmentation({f.key}, {f.truth[0]});
  EXPECT_GE(s.label_consistency, 0.98);
}

TEST(Family, SpatialPropagationRecoversThePartIds) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  for (const std::string name : {"dolphin", "fluent-emoji-flat__automobile", "noto__teapot"}) {
    const std::filesystem::path path = name == "dolphin" ? testing::SourceDir() / "examples/dolphin.svg"
                                                         : testing::SharedDataDir() / "dev" / (name + ".svg");
    ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing";
    const Family f = RenderFamily(path, 256);
    const SegmentationScore geometric = Propagate(f, SegmentationMode::kSpatial, MemoryRead::kGeometric);
    const SegmentationScore appearance = Propagate(f, SegmentationMode::kSpatial, MemoryRead::kAppearance);
    const SegmentationScore none = Propagate(f, SegmentationMode::kNone, MemoryRead::kGeometric);
    std::printf("%s: geometric mIoU %.3f consistency %.3f; appearance %.3f / %.3f; none %.3f / %.3f\n", name.c_str(),
                geometric.mean_iou, geometric.label_consistency, appearance.mean_iou, appearance.label_consistency,
                none.mean_iou, none.label_consistency);
    // Regression floors at 256 px, below what was measured on 2026-12-15 (dolphin 0.88 / 0.988,
    // automobile 0.84 / 0.961, teapot 0.67 / 0.924 for the geometric read). The targets
    // (0.95 geometric, 0.85 appearance) are not met yet; docs/ablation.md has the dev-set figures.
    const bool teapot = name == "noto__teapot";
    EXPECT_GE(geometric.mean_iou, teapot ? 0.6 : 0.8) << name;
    EXPECT_GE(geometric.label_consistency, teapot ? 0.88 : 0.94) << name;
    EXPECT_GE(appearance.label_consistency, teapot ? 0.6 : 0.9) << name;
    EXPECT_GT(geometric.mean_iou, appearance.mean_iou) << name;
    EXPECT_GT(appearance.mean_iou, none.mean_iou) << name;
  }
}

}  // namespace
}  // namespace svg360
