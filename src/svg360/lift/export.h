// Exports of a lifted asset for other tools: OBJ (+ MTL, one object per part with its colour)
// and the INRIA 3D Gaussian Splatting PLY layout with an extra integer `part` property.
#pragma once

#include <filesystem>

#include "svg360/lift/asset.h"
#include "svg360/svg/drawing.h"

namespace svg360 {

// Writes FILE.obj and FILE.mtl. Throws InputError for an unsupported extension.
void ExportMesh(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path);
// One Gaussian per triangle: centre at the centroid, flat along the face, colour and part from
// the texture at the centroid (SH degree 0, f_dc = (rgb - 0.5) / 0.28209479).
void ExportGaussiansPly(const Asset3D& asset, const std::filesystem::path& path);

}  // namespace svg360
