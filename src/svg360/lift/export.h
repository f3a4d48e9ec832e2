// Exports of a lifted asset for other tools: OBJ (+ MTL, one object per part with its colour)
// and the INRIA 3D Gaussian Splatting PLY layout with an extra integer `part` property.
#pragma once

#include <filesystem>

#include "svg360/lift/asset.h"
#include "svg360/svg/drawing.h"

namespace svg360 {

// FILE.obj (+ FILE.mtl beside it: one object and flat material per part) or FILE.glb (binary
// glTF 2.0: the bodies' textures packed into one atlas, one primitive per part with a material
// named "part-ID"). Throws InputError for another extension.
void ExportMesh(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path);

// The lifted surface as 3D Gaussians: every triangle is covered by a barycentric lattice of
// flat discs (in-plane sigma 0.4 of the lattice step, 0.1 of that along the normal, opacity
// 0.99), about `target_count` in all; colour (SH degree 0: f_dc = (rgb - 0.5) / C0) and part
// from the texture under each disc.
GaussianCloud GaussiansFromAsset(const Asset3D& asset, size_t target_count);
// GaussiansFromAsset written as an INRIA 3DGS PLY with an integer `part` property.
void ExportGaussiansPly(const Asset3D& asset, const std::filesystem::path& path, size_t target_count = 200000);

}  // namespace svg360
