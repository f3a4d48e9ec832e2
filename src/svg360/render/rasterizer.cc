// The z-buffer renderer's driver: per view, project the vertices, keep the faces the view sees,
// bin them into tiles, then per tile rasterize (raster_tiles.h) and resolve its pixels
// (resolve.h) through the surface reader (surface_reader.h).
#include "svg360/render/rasterizer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "svg360/render/raster_tiles.h"
#include "svg360/render/resolve.h"
#include "svg360/render/splat.h"
#include "svg360/render/surface_reader.h"
#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360 {

using raster::BinFaces;
using raster::PixelSum;
using raster::ProjectVertices;
using raster::RasterizeTile;
using raster::ResolveRawTile;
using raster::ResolveTile;
using raster::ScreenVertex;
using raster::SelectVisibleFaces;
using raster::SurfaceReader;
using raster::TileBins;
using raster::TileLayers;
using raster::VisibleFaces;

void RenderOptions::Check() const {
  CheckOption(supersample >= 1 && supersample <= 8, "--supersample", "must be 1 to 8");
  CheckOption(toon_threshold >= 0 && toon_threshold < 1, "toon threshold", "must be in [0, 1)");
  CheckOption(toon_darken > 0 && toon_darken <= 1, "toon darken", "must be in (0, 1]");
}

Camera CameraFor(const Asset3D& asset, const ViewAngle& view) {
  return Camera(view, asset.view_size, asset.scale, asset.center.x(), asset.center.y());
}

namespace {

// Tiles of 64 x 64 pixels: at 3 x 3 samples a tile's depth and face buffers (288 KiB) stay in
// a 1 MiB L2 cache, and a view never holds a full-resolution sample buffer (docs/benchmarks.md
// has the tile sizes tried).
constexpr int kTilePixels = 64;

// RenderView's per-view buffers, kept by each thread from view to view.
struct RenderScratch {
  std::vector<ScreenVertex> screen;
  VisibleFaces visible;
  TileBins bins;
  TileLayers layers;
  bool in_use = false;
};
struct ScratchLease {
  explicit ScratchLease(RenderScratch& s) : scratch(s) { scratch.in_use = true; }
  ~ScratchLease() { scratch.in_use = false; }
  RenderScratch& scratch;
};

ViewRender BlankView(const Camera& camera, int ss, bool keep_samples, int sample_id_type) {
  const int size = camera.size();
  ViewRender out;
  out.view = camera.view();
  // Filled by memset and fill_n: cv::Mat::setTo copies a Scalar's pattern piece by piece (with
  // the background tiles' clearing, 1.4 % of a run).
  out.rgba.create(size, size, CV_8UC4);
  out.labels.create(size, size, CV_16U);
  out.depth.create(size, size, CV_32F);
  std::memset(out.rgba.data, 0, out.rgba.total() * out.rgba.elemSize());
  std::memset(out.labels.data, 0, out.labels.total() * out.labels.elemSize());
  std::fill_n(out.depth.ptr<float>(), out.depth.total(), std::numeric_limits<float>::infinity());
  out.supersample = ss;
  // Not cleared here: ResolvePixel writes every sample of a tile with faces, RenderView clears
  // the others (the buffer is 9 x a view's pixels; writing it twice was 7 % of a run).
  if (keep_samples) out.sample_labels.create(size * ss, size * ss, sample_id_type);
  return out;
}

}  // namespace

// The z-buffer renderer, per view: project, keep the faces the view sees, bin them into tiles,
// then per tile rasterize (opaque, then see-through) and resolve its pixels.
ViewRender RenderView(const Asset3D& asset, const Camera& camera, const RenderOptions& options,
                      const FaceTexels* texels) {
  options.Check();
  if (IsGaussianAsset(asset)) return SplatView(asset.gaussians, camera, options);
  const FaceTexels own = texels ? FaceTexels{} : SolidFaceTexels(asset);
  const int size = camera.size(), ss = options.supersample, n = size * ss;
  // A thread's views share one set of per-view buffers (megabytes each) instead of allocating
  // and freeing them per view (a third less peak memory at the same speed). A nested call on the
  // same thread (none today) takes buffers of its own.
  thread_local RenderScratch thread_scratch;
  RenderScratch own_scratch;
  RenderScratch& scratch = thread_scratch.in_use ? own_scratch : thread_scratch;
  const ScratchLease lease(scratch);
  std::vector<ScreenVertex>& screen = scratch.screen;
  VisibleFaces& visible = scratch.visible;
  TileBins& bins = scratch.bins;
  ProjectVertices(asset.mesh, camera, ss, screen);
  SelectVisibleFaces(asset, screen, n, visible);
  const SurfaceReader reader(asset, screen, visible, camera, options, texels ? *texels : own);
  BinFaces(visible, n, kTilePixels * ss, bins);

  const FaceTexels& surface_texels = texels ? *texels : own;
  ViewRender out = BlankView(camera, ss, options.keep_samples, surface_texels.max_label <= 255 ? CV_8U : CV_16U);
  // Sample words where every tile takes the raw resolve; slots where some see-through face
  // sends a tile through the general one (ResolvePixel reads slots).
  const bool any_clear = std::find(visible.clear.begin(), visible.clear.end(), 1) != visible.clear.end();
  const int* words = reader.ReadsRawTexels() && !any_clear ? reader.Words().data() : nullptr;
  TileLayers& layers = scratch.layers;
  PixelSum sum;
  for (int t = 0; t < bins.columns * bins.rows; ++t) {
    if (bins.start[t] == bins.start[t + 1]) {  // nothing there: background
      if (options.keep_samples) {
        const cv::Rect r = bins.Rect(t, n);
        for (int y = r.y; y < r.y + r.height; ++y)
          std::memset(out.sample_labels.ptr(y) + r.x * out.sample_labels.elemSize(), 0, size_t(r.width) * out.sample_labels.elemSize());
      }
      continue;
    }
    RasterizeTile(bins, t, n, visible, words, layers);
    if (!layers.any_clear && reader.ReadsRawTexels()) {
      ResolveRawTile(layers, reader, ss, options.keep_samples, out);
      continue;
    }
    ResolveTile(layers, reader, ss, options.keep_samples, sum, out);
  }
  if (!asset.bodies.empty()) out.from_input = InputProjection{camera, asset.size, asset.input_center};
  return out;
}

std::vector<ViewRender> RenderViews(const Asset3D& asset, const std::vector<ViewAngle>& views,
                                    const RenderOptions& options) {
  options.Check();
  std::vector<ViewRender> out(views.size());
  const FaceTexels texels = SolidFaceTexels(asset);
  Progress progress("render: views", static_cast<int>(views.size()));
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    out[i] = RenderView(asset, CameraFor(asset, views[i]), options, &texels);
    progress.Tick();
  });
  return out;
}

}  // namespace svg360
