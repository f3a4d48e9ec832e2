// 3D Gaussians in the INRIA 3DGS PLY layout, as the reference implementation and TRELLIS write
// them: x y z, f_dc_0..2, f_rest_* (SH degree 0-3, channel-major), opacity (logit),
// scale_0..2 (log), rot_0..3 (w first), optionally an integer `part` (our exports). The reader,
// for foreign files too, is import/gaussian_ply_reader.h.
#pragma once

#include <filesystem>

#include "svg360/lift/asset.h"

namespace svg360 {

// Writes `cloud` (object axes) as binary little-endian INRIA PLY, with `part` when it has labels
// and a `comment svg360` line so that reading it back detects our axes.
void WriteGaussianPly(const GaussianCloud& cloud, const std::filesystem::path& path);

}  // namespace svg360
