// Cameras on the viewing sphere (../shared/DESIGN.md, "Coordinates and cameras").
//
// Object space: x right, y up, z toward the viewer of the input SVG; one object unit = the
// input raster's side (the longest canvas side). A view is (yaw, pitch) in degrees; yaw 0 /
// pitch 0 is the input view, positive yaw moves the camera toward +x (so the object's right
// side comes into view), positive pitch moves it up (pitch 90 = top view).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace svg360 {

struct ViewAngle {
  double yaw = 0;    // degrees, any value (kept as given, e.g. 0..345)
  double pitch = 0;  // degrees, -90..90
};

// The paper's view direction u(yaw, pitch) = [cos p cos y, sin p, cos p sin y] (SVG360 eq. 1).
Eigen::Vector3d PaperViewDirection(const ViewAngle& view);
// Angular distance between two views in degrees: atan2(|u_i x u_j|, clip(u_i . u_j, -1, 1))
// (SVG360 eq. 2).
double AngularDistanceDeg(const ViewAngle& a, const ViewAngle& b);

// An orthographic camera with one scale for every view, so sizes stay comparable.
class Camera {
 public:
  // `size`: image side in pixels; `scale`: pixels per object unit; (`center_x`, `center_y`): the
  // image position (continuous pixel coordinates, pixel i spans [i, i+1)) of the object origin.
  Camera(ViewAngle view, int size, double scale, double center_x, double center_y);

  const ViewAngle& view() const { return view_; }
  int size() const { return size_; }
  double scale() const { return scale_; }
  // Camera axes in object space: right, up and back (toward the camera).
  const Eigen::Matrix3d& axes() const { return axes_; }
  // Unit vector from the origin toward the camera.
  Eigen::Vector3d ToCamera() const { return axes_.col(2); }

  // Image position (x, y in continuous pixel coordinates) and depth (object units, smaller =
  // closer to the camera) of an object-space point.
  // Inline: it runs once per Gaussian per view when splatting.
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = axes_.transpose() * p;
    return {center_x_ + scale_ * q.x(), center_y_ - scale_ * q.y(), -q.z()};
  }
  // The inverse of Project: the object-space point at image position (x, y) and `depth`.
  Eigen::Vector3d Unproject(double x, double y, double depth) const;
  double center_x() const { return center_x_; }
  double center_y() const { return center_y_; }

 private:
  ViewAngle view_;
  int size_;
  double scale_, center_x_, center_y_;
  Eigen::Matrix3d axes_;
};

// "000_yaw000_pitch+00": view index, yaw and signed pitch, as used for every per-view file.
std::string ViewStem(int index, const ViewAngle& view);

// The default 51-view grid: yaw every 15 deg at pitch 0 and at pitch 45 (48 views), then
// (yaw 0, pitch -45), top (pitch 90) and bottom (pitch -90). View 0 is the input view.
std::vector<ViewAngle> DefaultGrid();

// Parses a grid: "default"; a product "yaw=A:B:STEP,pitch=C:D:STEP" (B exclusive for yaw,
// inclusive for pitch; a single value "pitch=0" is allowed); or an explicit list
// "0/0;90/0;180/-30" of yaw/pitch pairs. Views repeat-free, view 0 must be (0, 0) and is put
// first when present. Throws InputError with the reason for bad specs.
std::vector<ViewAngle> ParseGrid(const std::string& spec, int max_views = 1000);
// The views as an explicit list spec ("0/0;90/0;180/-30") that ParseGrid reads back to them.
std::string GridSpec(const std::vector<ViewAngle>& views);

}  // namespace svg360
