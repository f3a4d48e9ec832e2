// CPU EWA splatting of 3D Gaussians (SVG360 §3.1 renders TRELLIS's Gaussians this way), after
// the 3DGS reference rasterizer (Kerbl et al. 2023, §4 and its CUDA forward pass):
//   - 3D covariance Sigma = R S^2 R^T, projected with the camera's Jacobian (our cameras are
//     orthographic, so J is the constant 2x3 image-plane projection times the scale) plus a
//     low-pass of 0.3 px^2 on the 2D covariance (EWA's screen-space filter);
//   - footprints binned into 16x16 pixel tiles (the reference: a 3 sigma square of the larger
//     eigenvalue; here the ellipse's box where alpha can still reach 1/255, which keeps the
//     same pixels and is far tighter for Gaussians seen edge-on);
//   - per tile, Gaussians sorted front to back (ties by index, so the order is total), blended
//     with alpha = min(0.99, opacity * G), skipped when alpha < 1/255, stopped when the
//     transmittance would fall below 1e-4;
//   - colour from the SH (degree 0-3) in the viewing direction, + 0.5, clamped at 0.
// Per view: straight RGBA, median depth (where the transmittance crosses 0.5) and, per pixel,
// the part with the largest accumulated weight alpha * T. Pixels count as covered (labels,
// depth) where the accumulated alpha reaches 0.5. Tiles run in parallel; every pixel's result
// depends only on the sorted list, so the bytes do not depend on the thread count.
#pragma once

#include "svg360/camera/camera.h"
#include "svg360/lift/asset.h"
#include "svg360/render/rasterizer.h"

namespace svg360 {

struct SplatStats {
  size_t visible = 0;       // Gaussians with a footprint inside the image
  size_t tile_entries = 0;  // (tile, Gaussian) pairs sorted
};

// `unlabelled_label`: the label written to covered pixels when the cloud has no labels (so
// that coverage stays visible to later stages).
ViewRender SplatView(const GaussianCloud& cloud, const Camera& camera, const RenderOptions& options,
                     SplatStats* stats = nullptr, uint16_t unlabelled_label = 1);

// The view-dependent colour of Gaussian `index` seen along `direction` (unit, object space,
// from the camera toward the scene), as in the reference's computeColorFromSH.
Eigen::Vector3f GaussianColor(const GaussianCloud& cloud, size_t index, const Eigen::Vector3f& direction);

}  // namespace svg360
