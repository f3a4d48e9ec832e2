#include "svg360/render/splat.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <fstream>
#include <random>

#include "svg360/import/gaussian_ply_reader.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

constexpr float kC0 = 0.28209479177387814f;

// One Gaussian of colour `rgb` (0..1) with the given linear scales and rotation.
void AddGaussian(GaussianCloud& g, Eigen::Vector3f position, Eigen::Vector3f scales, Eigen::Quaternionf rotation,
                 float opacity, Eigen::Vector3f rgb, uint16_t label = 0) {
  g.positions.push_back(position);
  g.scales.push_back(scales);
  g.rotations.push_back(rotation);
  g.opacities.push_back(opacity);
  g.sh.push_back((rgb.array() - 0.5f) / kC0);
  if (label) g.labels.push_back(label);
}

// 128 px, 100 px per object unit, the origin on the centre of pixel (64, 64).
Camera TestCamera(double yaw = 0, double pitch = 0) { return Camera({yaw, pitch}, 128, 100, 64.5, 64.5); }

// Fits ln(alpha / peak) = -1/2 d^T C d over the pixels whose alpha lies in [lo, hi] * peak and
// returns the 2D covariance C^-1 (pixels^2).
Eigen::Matrix2d FitCovariance(const cv::Mat& rgba, double cx, double cy, double peak) {
  Eigen::MatrixXd a(0, 3);
  std::vector<double> b;
  std::vector<Eigen::Vector3d> rows;
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const double alpha = rgba.at<cv::Vec4b>(y, x)[3];
      if (alpha < 0.15 * peak || alpha > 0.85 * peak) continue;
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      rows.emplace_back(-0.5 * dx * dx, -dx * dy, -0.5 * dy * dy);
      b.push_back(std::log(alpha / peak));
    }
  a.resize(long(rows.size()), 3);
  Eigen::VectorXd rhs(long(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) a.row(long(i)) = rows[i].transpose(), rhs[long(i)] = b[i];
  const Eigen::Vector3d conic = a.colPivHouseholderQr().solve(rhs);
  Eigen::Matrix2d c;
  c << conic[0], conic[1], conic[1], conic[2];
  return c.inverse();
}

TEST(Splat, IsotropicGaussianRendersTheExpected2DGaussian) {
  GaussianCloud g;
  const float sigma = 0.05f, opacity = 0.8f;  // 5 px at 100 px per unit
  AddGaussian(g, {0, 0, 0}, {sigma, sigma, sigma}, Eigen::Quaternionf::Identity(), opacity, {1, 1, 1});
  const ViewRender r = SplatView(g, TestCamera(), RenderOptions{});
  // The peak is the opacity (the pixel centre sits on the mean), within 1 %.
  EXPECT_NEAR(r.rgba.at<cv::Vec4b>(64, 64)[3], opacity * 255, 0.01 * opacity * 255);
  EXPECT_EQ(r.rgba.at<cv::Vec4b>(64, 64)[0], 255);
  // sigma^2 in pixels = (5 px)^2 + the 0.3 px^2 low-pass, within 1 %.
  const Eigen::Matrix2d cov = FitCovariance(r.rgba, 64.5, 64.5, opacity * 255);
  const double expected = std::sqrt(25.0 + 0.3);
  EXPECT_NEAR(std::sqrt(cov(0, 0)), expected, 0.01 * expected);
  EXPECT_NEAR(std::sqrt(cov(1, 1)), expected, 0.01 * expected);
  EXPECT_NEAR(cov(0, 1), 0, 0.05);
  // Nothing beyond the 3 sigma footprint; the median depth is the mean's depth.
  EXPECT_EQ(r.rgba.at<cv::Vec4b>(64, 64 + 17)[3], 0);
  EXPECT_FLOAT_EQ(r.depth.at<float>(64, 64), 0.f);
}

TEST(Splat, RotatedAnisotropicGaussianGivesTheExpectedEllipse) {
  // A disc flat along its local z, turned 90 deg about x (now flat along y, the image's
  // vertical), then 30 deg about z (the view axis): an ellipse with axes 6 px and 1.5 px, its
  // major axis at -30 deg in image coordinates (y down).
  GaussianCloud g;
  const Eigen::Quaternionf q = Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 6), Eigen::Vector3f::UnitZ())) *
                               Eigen::Quaternionf(Eigen::AngleAxisf(float(M_PI / 2), Eigen::Vector3f::UnitX()));
  AddGaussian(g, {0, 0, 0}, {0.06f, 0.06f, 0.015f}, q, 0.9f, {1, 1, 1});
  const ViewRender r = SplatView(g, TestCamera(), RenderOptions{});
  const Eigen::Matrix2d cov = FitCovariance(r.rgba, 64.5, 64.5, 0.9 * 255);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double minor = std::sqrt(eig.eigenvalues()[0]), major = std::sqrt(eig.eigenvalues()[1]);
  EXPECT_NEAR(major, std::sqrt(36 + 0.3), 0.01 * std::sqrt(36.3));
  EXPECT_NEAR(minor, std::sqrt(2.25 + 0.3), 0.02 * std::sqrt(2.55));
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);
  double angle = std::atan2(axis.y(), axis.x()) * 180 / M_PI;
  if (angle > 90) angle -= 180;
  if (angle < -90) angle += 180;
  EXPECT_NEAR(angle, -30, 1.0);
}

TEST(Splat, BlendsFrontToBackAndReportsTheDominantPart) {
  GaussianCloud g;
  // Red in front (z toward the camera at yaw 0), blue behind; both nearly opaque.
  AddGaussian(g, {0, 0, -0.1f}, {0.05f, 0.05f, 0.05f}, Eigen::Quaternionf::Identity(), 0.95f, {0, 0, 1}, 2);
  AddGaussian(g, {0, 0, 0.1f}, {0.05f, 0.05f, 0.05f}, Eigen::Quaternionf::Identity(), 0.95f, {1, 0, 0}, 1);
  const ViewRender front = SplatView(g, TestCamera(0), RenderOptions{});
  const cv::Vec4b c = front.rgba.at<cv::Vec4b>(64, 64);
  EXPECT_GT(c[0], 235);
  EXPECT_LT(c[2], 20);
  EXPECT_EQ(front.labels.at<uint16_t>(64, 64), 1);
  EXPECT_NEAR(front.depth.at<float>(64, 64), -0.1f, 1e-6);
  const ViewRender back = SplatView(g, TestCamera(180), RenderOptions{});
  EXPECT_GT(back.rgba.at<cv::Vec4b>(64, 64)[2], 235);
  EXPECT_EQ(back.labels.at<uint16_t>(64, 64), 2);
}

TEST(Splat, ViewDependentColourFollowsTheDegreeOneHarmonics) {
  GaussianCloud g;
  g.sh_degree = 1;
  g.positions = {{0, 0, 0}};
  g.scales = {{0.05f, 0.05f, 0.05f}};
  g.rotations = {Eigen::Quaternionf::Identity()};
  g.opacities = {0.9f};
  // Grey DC, and a red term along the viewing direction's x (coefficient index 3: -C1 x).
  g.sh = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {-0.5f, 0, 0}};
  // From yaw 90 the camera looks along -x: red = 0.5 + C1 * 0.5; from yaw -90 along +x.
  const float c1 = 0.4886025119029199f;
  EXPECT_NEAR(GaussianColor(g, 0, {-1, 0, 0}).x(), 0.5f - c1 * 0.5f, 1e-6);
  EXPECT_NEAR(GaussianColor(g, 0, {1, 0, 0}).x(), 0.5f + c1 * 0.5f, 1e-6);
  const ViewRender left = SplatView(g, TestCamera(-90), RenderOptions{});
  const ViewRender right = SplatView(g, TestCamera(90), RenderOptions{});
  EXPECT_NEAR(left.rgba.at<cv::Vec4b>(64, 64)[0], (0.5f + c1 * 0.5f) * 255, 1.5);
  EXPECT_NEAR(right.rgba.at<cv::Vec4b>(64, 64)[0], (0.5f - c1 * 0.5f) * 255, 1.5);
}

TEST(Splat, SameBytesWhateverTheThreadCount) {
  GaussianCloud g;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f), s(0.005f, 0.04f), c(0, 1);
  for (int i = 0; i < 20000; ++i) {
    AddGaussian(g, {u(rng), u(rng), u(rng)}, {s(rng), s(rng), s(rng)},
                Eigen::Quaternionf(c(rng), c(rng) - 0.5f, c(rng) - 0.5f, c(rng) - 0.5f).normalized(), c(rng),
                {c(rng), c(rng), c(rng)}, uint16_t(1 + i % 5));
  }
  ViewRender one, all;
  {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, 1);
    one = SplatView(g, TestCamera(30, 20), RenderOptions{});
  }
  all = SplatView(g, TestCamera(30, 20), RenderOptions{});
  EXPECT_EQ(cv::norm(one.rgba, all.rgba, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(one.labels, all.labels, cv::NORM_INF), 0);
  EXPECT_GT(cv::countNonZero(one.labels), 5000);
}

// TRELLIS's own cameras (representations rendered with utils3d's OpenCV-style look-at): eye at
// r (sin t cos p, cos t cos p, sin p) in its z-up frame, looking at the origin, up +z. Returns
// the image offset (right, down) of a point, in object units (orthographic part of the view).
Eigen::Vector2d TrellisImageOffset(const Eigen::Vector3d& point, double yaw_deg, double pitch_deg) {
  const double t = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180;
  const Eigen::Vector3d eye(std::sin(t) * std::cos(p), std::cos(t) * std::cos(p), std::sin(p));
  const Eigen::Vector3d forward = -eye.normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  return {point.dot(right), point.dot(down)};
}

TEST(Splat, TrellisPlyPointsLandWhereTrellisCamerasShowThem) {
  // Points on +x, +y and +z of TRELLIS's frame, saved as its save_ply does: p = (x, -z, y).
  const std::vector<Eigen::Vector3d> trellis = {{0.3, 0, 0}, {0, 0.3, 0}, {0, 0, 0.3}};
  const auto dir = testing::TempDir("splat_trellis_axes");
  const auto path = dir / "trellis.ply";
  {
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 3\n";
    for (const char* n : {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1",
                          "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
      out << "property float " << n << "\n";
    out << "end_header\n";
    for (const Eigen::Vector3d& p : trellis) {
      const float v[17] = {float(p.x()), float(-p.z()), float(p.y()), 0, 0, 0, 1.8f, 1.8f, 1.8f, 4.f,
                           std::log(0.02f), std::log(0.02f), std::log(0.02f), 1, 0, 0, 0};
      out.write(reinterpret_cast<const char*>(v), sizeof v);
    }
  }
  PlyReport report;
  const GaussianCloud g = ReadGaussianPly(path, PlyAxes::kDetect, &report);
  EXPECT_EQ(report.axes, PlyAxes::kTrellis);
  ASSERT_EQ(g.size(), 3u);
  // TRELLIS yaw t is our yaw -t; pitch is the same.
  for (double yaw : {0.0, 45.0, 90.0, 180.0, 270.0})
    for (double pitch : {0.0, 30.0, -30.0}) {
      const Camera camera({-yaw, pitch}, 128, 100, 64, 64);
      for (size_t i = 0; i < 3; ++i) {
        const Eigen::Vector3d p = camera.Project(g.positions[i].cast<double>());
        const Eigen::Vector2d expected = TrellisImageOffset(trellis[i], yaw, pitch);
        EXPECT_NEAR((p.x() - 64) / 100, expected.x(), 1e-5) << "point " << i << " yaw " << yaw << " pitch " << pitch;
        EXPECT_NEAR((p.y() - 64) / 100, expected.y(), 1e-5) << "point " << i << " yaw " << yaw << " pitch " << pitch;
      }
    }
  // And the splatted blob of TRELLIS's +x point sits left of centre at TRELLIS yaw 0 (its camera
  // looks along -y with +x to the image's left).
  const ViewRender r = SplatView(g, Camera({0, 0}, 128, 100, 64, 64), RenderOptions{});
  EXPECT_GT(r.rgba.at<cv::Vec4b>(64, 64 - 30)[3], 200);  // +x of TRELLIS
  EXPECT_GT(r.rgba.at<cv::Vec4b>(64 - 30, 64)[3], 200);  // +z of TRELLIS: up
  EXPECT_EQ(r.rgba.at<cv::Vec4b>(64, 64 + 30)[3], 0);
}

}  // namespace
}  // namespace svg360
