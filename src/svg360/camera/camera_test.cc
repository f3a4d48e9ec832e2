#include "svg360/camera/camera.h"

#include <gtest/gtest.h>

#include "svg360/util/error.h"

namespace svg360 {
namespace {

TEST(Camera, AngularDistanceFollowsEquation2) {
  EXPECT_NEAR(AngularDistanceDeg({0, 0}, {90, 0}), 90, 1e-9);
  EXPECT_NEAR(AngularDistanceDeg({0, 0}, {180, 0}), 180, 1e-9);
  EXPECT_NEAR(AngularDistanceDeg({350, 0}, {10, 0}), 20, 1e-9);
  EXPECT_NEAR(AngularDistanceDeg({0, 90}, {123, 90}), 0, 1e-6);  // every yaw at the pole is one view
  EXPECT_NEAR(AngularDistanceDeg({0, 45}, {0, -45}), 90, 1e-9);
}

TEST(Camera, InputViewIsTheIdentity) {
  const Camera cam({0, 0}, 512, 512, 256, 256);
  const Eigen::Vector3d p = cam.Project({0.25, 0.25, 0.1});
  EXPECT_NEAR(p.x(), 256 + 128, 1e-9);
  EXPECT_NEAR(p.y(), 256 - 128, 1e-9);
  EXPECT_NEAR(p.z(), -0.1, 1e-9);  // z toward the viewer = closer
}

TEST(Camera, YawNinetyLooksFromTheRight) {
  const Camera cam({90, 0}, 100, 100, 50, 50);
  EXPECT_TRUE(cam.ToCamera().isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  // A point toward the input viewer (+z) appears on the left of the side view.
  EXPECT_LT(cam.Project({0, 0, 0.2}).x(), 50);
  // The right side (+x) is closest.
  EXPECT_LT(cam.Project({0.3, 0, 0}).z(), cam.Project({-0.3, 0, 0}).z());
}

TEST(Camera, TopViewHasAConsistentUp) {
  const Camera top({0, 90}, 100, 100, 50, 50);
  EXPECT_TRUE(top.ToCamera().isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  // Front of the object (+z) at the bottom of the top view, as on the pitch-45 ring.
  EXPECT_GT(top.Project({0, 0, 0.3}).y(), 50);
  const Camera high({0, 45}, 100, 100, 50, 50);
  EXPECT_GT(high.Project({0, 0, 0.3}).y(), 50);
  // Axes are orthonormal.
  EXPECT_TRUE((top.axes().transpose() * top.axes()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(Grid, DefaultHas51ViewsInputFirst) {
  const auto grid = DefaultGrid();
  ASSERT_EQ(grid.size(), 51u);
  EXPECT_EQ(grid[0].yaw, 0);
  EXPECT_EQ(grid[0].pitch, 0);
  EXPECT_EQ(ParseGrid("default").size(), 51u);
  EXPECT_EQ(ViewStem(0, grid[0]), "000_yaw000_pitch+00");
  EXPECT_EQ(ViewStem(48, grid[48]), "048_yaw000_pitch-45");
}

TEST(Grid, ParsesRangesAndLists) {
  const auto grid = ParseGrid("yaw=0:360:30,pitch=-30:60:30");
  EXPECT_EQ(grid.size(), 12u * 4u);
  const auto list = ParseGrid("90/0;0/0;180/-30");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].yaw, 0);  // input view moved first
  EXPECT_EQ(ParseGrid("yaw=0:360:90,pitch=0:90:90").size(), 5u);  // one view at the pole
}

TEST(Grid, RejectsBadSpecs) {
  for (const char* bad : {"yaw=0:360", "yaw=a:b:c", "yaw=0:360:0", "pitch=0:100:10", "roll=0:1:1", "90/0",
                          "0/0;1", "yaw=0:360:0.001", "yaw=10:20:5"}) {
    EXPECT_THROW(ParseGrid(bad), InputError) << bad;
  }
}

}  // namespace
}  // namespace svg360
