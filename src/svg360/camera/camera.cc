#include "svg360/camera/camera.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace svg360 {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}

Eigen::Vector3d PaperViewDirection(const ViewAngle& view) {
  const double y = view.yaw * kDegToRad, p = view.pitch * kDegToRad;
  return {std::cos(p) * std::cos(y), std::sin(p), std::cos(p) * std::sin(y)};
}

double AngularDistanceDeg(const ViewAngle& a, const ViewAngle& b) {
  const Eigen::Vector3d ua = PaperViewDirection(a), ub = PaperViewDirection(b);
  const double d = std::atan2(ua.cross(ub).norm(), std::clamp(ua.dot(ub), -1.0, 1.0));
  return d / kDegToRad;
}

Camera::Camera(ViewAngle view, int size, double scale, double center_x, double center_y)
    : view_(view), size_(size), scale_(scale), center_x_(center_x), center_y_(center_y) {
  // Rotate the input camera (at +z, right +x, up +y) first by -pitch about x, then by yaw about
  // y. At the poles this keeps "up" continuous with the pitch-45 ring (top view: up = -z at
  // yaw 0), so no view has an undefined up vector.
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(view.yaw * kDegToRad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(-view.pitch * kDegToRad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  axes_ = rotation;
}

Eigen::Vector3d Camera::Unproject(double x, double y, double depth) const {
  const Eigen::Vector3d q((x - center_x_) / scale_, (center_y_ - y) / scale_, -depth);
  return axes_ * q;
}

std::string ViewStem(int index, const ViewAngle& view) {
  char buffer[64];
  const long yaw = std::lround(view.yaw), pitch = std::lround(view.pitch);
  std::snprintf(buffer, sizeof buffer, "%03d_yaw%03ld_pitch%c%02ld", index, yaw, pitch < 0 ? '-' : '+',
                std::labs(pitch));
  return buffer;
}

std::vector<ViewAngle> DefaultGrid() {
  std::vector<ViewAngle> views;
  for (double pitch : {0.0, 45.0}) {
    for (int yaw = 0; yaw < 360; yaw += 15) views.push_back({double(yaw), pitch});
  }
  views.push_back({0, -45});
  views.push_back({0, 90});
  views.push_back({0, -90});
  return views;
}

}  // namespace svg360
