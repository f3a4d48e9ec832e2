// The software renderer: a z-buffer triangle rasterizer with supersampling, run for every view
// of the grid in parallel (each view on one thread, so results do not depend on the thread
// count). Per view: straight-alpha RGBA, the part id of the front-most surface and depth.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/camera/camera.h"
#include "svg360/lift/asset.h"
#include "svg360/render/view_render.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

enum class Shading {
  kFlat,  // the texture's colours as they are: the look of the input
  kToon,  // plus one darker band on surfaces turned away from the viewer
};
inline constexpr EnumNames<Shading, 2> kShadingNames{{{Shading::kFlat, "flat"}, {Shading::kToon, "toon"}}};
inline std::string ToString(Shading value) { return NameOf(kShadingNames, value); }

// How splatting low-passes each 2D Gaussian (render/splat.h).
enum class SplatFilter {
  kAuto,         // the pipeline picks: antialiased for svg360's own exports, else reference
  kReference,    // + 0.3 px^2 on the covariance, as the 3DGS reference rasterizer (and TRELLIS)
  kAntialiased,  // the same, with the opacity scaled to keep the Gaussian's mass (Mip-Splatting)
};
inline constexpr EnumNames<SplatFilter, 3> kSplatFilterNames{{{SplatFilter::kAuto, "auto"}, {SplatFilter::kReference, "reference"}, {SplatFilter::kAntialiased, "antialiased"}}};
inline std::string ToString(SplatFilter value) { return NameOf(kSplatFilterNames, value); }

struct RenderOptions {
  // Samples per pixel side (antialiasing by supersampling). Default 3 (9 samples per pixel).
  int supersample = 3;
  Shading shading = Shading::kFlat;
  // Also return the part id of every sample (ViewRender::sample_labels), so that tracing can
  // place part boundaries with sub-pixel accuracy. Default on (the vectorizer uses it).
  bool keep_samples = true;
  // Toon: surfaces whose normal makes cos < this with the view direction are darkened.
  // Splatting only (Gaussian assets): the 2D filter. Default auto: reference for foreign files
  // (what 3DGS/TRELLIS assets were fitted with; SplatView treats auto so), antialiased for our
  // own exports, whose thin discs seen edge-on would otherwise dilate silhouettes by ~1 px.
  SplatFilter splat_filter = SplatFilter::kAuto;
  double toon_threshold = 0.3;
  double toon_darken = 0.82;

  void Check() const;
};

// The camera of `view` for `asset`: the input raster's scale and frame for every view, the
// object origin where the input drawing's centre is, so view (0, 0) overlays the input exactly.
Camera CameraFor(const Asset3D& asset, const ViewAngle& view);

// Per face of an asset's own bodies, the one texel value (colour and part id) it shows wherever
// it is drawn, where it shows one: a property of the asset, not of a view, so it is found once
// and shared by every view's resolve (a pixel whose faces all show one value needs no
// per-sample texture reads).
struct FaceTexels {
  // Per face: 1 << 48 | part id << 32 | the RGBA bytes (one uint32, memory order), or 0 where
  // the face spans several values.
  std::vector<uint64_t> value;
  // The distinct non-zero values, ascending, and per face the index of its value there (0
  // where value is 0): faces that show the same value share an index, which the rasterizer
  // writes per sample so that a pixel covered by several such faces needs no lookup.
  std::vector<uint64_t> distinct;
  std::vector<uint32_t> index;
  // The largest part id any sample can show (the bodies' label textures, the materials): up to
  // 255, ViewRender::sample_labels holds bytes.
  int max_label = 0;
};
FaceTexels SolidFaceTexels(const Asset3D& asset);

// The rasterizer's inner loop: AVX2 where the CPU has it (kAuto, the default), or the portable
// loop everywhere. Both give the same bytes (Render.Avx2KernelGivesThePortableBytes); the choice
// exists for that test and for timing one against the other.
enum class RasterKernel { kAuto, kPortable };
void SetRasterKernel(RasterKernel kernel);

// `texels`: SolidFaceTexels(asset) when the caller renders many views (else found here).
ViewRender RenderView(const Asset3D& asset, const Camera& camera, const RenderOptions& options,
                      const FaceTexels* texels = nullptr);
// All views, in parallel; result i belongs to views[i].
std::vector<ViewRender> RenderViews(const Asset3D& asset, const std::vector<ViewAngle>& views,
                                    const RenderOptions& options);

// All views in a labelled grid (thumbnails over white), for a person to look at.
// With `below` (one image per view), each thumbnail gets a second one under it (e.g. the path
// visualization of the traced SVG).
cv::Mat ContactSheet(const std::vector<cv::Mat>& rgba_views, const std::vector<std::string>& captions,
                     int thumb = 160, int columns = 12, const std::vector<cv::Mat>* below = nullptr);

}  // namespace svg360
