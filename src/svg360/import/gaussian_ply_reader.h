// Reading 3D Gaussians from a PLY in the INRIA 3DGS layout (lift/gaussian_ply.h), as the reference
// implementation and TRELLIS write them, for --lifter ply: (binary of either endianness or ASCII,
// SH degree 0-3, an optional integer `part`).
#pragma once

#include <filesystem>
#include <string>

#include "svg360/lift/asset.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

// Which axes the file uses.
//   trellis: TRELLIS's save_ply, which stores p_ply = (x, -z, y) of its z-up frame; its yaw-0
//            camera (at +y, looking at the origin) is our front view, so object = (-x, -y, z)
//            of the file (a half turn about z). TRELLIS's yaw t is our yaw -t.
//   inria:   the file's axes are ours (x right, y up, z toward the viewer); our own exports.
//   detect:  inria when the header says the file is ours (`comment svg360 ...`), else trellis.
enum class PlyAxes { kDetect, kTrellis, kInria };
inline constexpr EnumNames<PlyAxes, 3> kPlyAxesNames{{{PlyAxes::kDetect, "detect"}, {PlyAxes::kTrellis, "trellis"}, {PlyAxes::kInria, "inria"}}};
inline std::string ToString(PlyAxes value) { return NameOf(kPlyAxesNames, value); }
// file point -> object point.
Eigen::Matrix3f PlyAxesToObject(PlyAxes axes);

struct PlyReport {
  std::string format;  // "binary_little_endian" | "binary_big_endian" | "ascii"
  size_t gaussians = 0;
  int sh_degree = 0;
  bool has_labels = false;
  PlyAxes axes = PlyAxes::kTrellis;  // as resolved
  std::string axes_reason;
  bool written_by_svg360 = false;  // the header's `comment svg360`: our object units and axes
};

// Reads a Gaussian PLY into object axes. Throws InputError naming the file and the problem for
// anything malformed: not a PLY, unknown format or type, missing or list properties, a header
// that claims more data than the file holds, 0 Gaussians, NaN/inf or absurd values.
GaussianCloud ReadGaussianPly(const std::filesystem::path& path, PlyAxes axes, PlyReport* report = nullptr);

}  // namespace svg360
