// The rasterizer's first half (internal to render/): vertices in fixed-point sample space, the
// faces a view sees with their edge functions, the view cut into tiles, and each tile's
// z-buffered samples (the nearest opaque face, and the nearest see-through face in front of it).
// surface_reader.h reads what a sample shows, resolve.h turns a tile's samples into pixels, and
// rasterizer.cc drives the three per view.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <vector>

#if defined(__x86_64__) && defined(__GNUC__)
#define SVG360_AVX2_KERNEL 1
#include <immintrin.h>
#endif

#include "svg360/camera/camera.h"
#include "svg360/lift/asset.h"

namespace svg360::raster {

constexpr int kSubBits = 8;  // fixed-point sub-sample precision for the edge functions
constexpr int64_t kOne = int64_t{1} << kSubBits;

struct ScreenVertex {
  int64_t x, y;  // fixed point, sample space
  double fx, fy; // float, sample space
  float z;
};

// Samples past the end of a tile's buffers that the AVX2 span may read and write back.
constexpr size_t kSpanPad = 8;

// The samples of one tile of a view: depth and the index of the visible face seen there
// (-1 = none), or its sample word (SurfaceReader::Words). Tiles are cache-sized, so a view
// never holds a full-resolution sample buffer.
struct TileBuffer {
  cv::Rect rect;  // in samples
  std::vector<float> depth;
  std::vector<int> face;
  void Reset(const cv::Rect& r) {
    rect = r;
    depth.assign(size_t(r.area()) + kSpanPad, std::numeric_limits<float>::infinity());
    face.assign(size_t(r.area()) + kSpanPad, -1);
  }
};

// A face set up once per view for the edge-function loop: oriented counter-clockwise on screen,
// each edge function E_k(x, y) = c_k + a_k x + b_k y over sample indices (fixed point, exact), a
// sample inside when E_k > limit_k for all three (the limits carry the ownership rule), its
// depth the barycentric blend of the vertex depths.
struct TriangleSetup {
  // Left unset: SelectVisibleFaces emplaces one per visible face and SetUpTriangle writes every
  // member; value-initialising the 152 bytes first (rep stos) was a fifth of that loop.
  TriangleSetup() {}
  int64_t c[3], a[3], b[3], limit[3];
  double z[3], inv_area;
  double z_step;  // the depth's change per sample to the right
  cv::Rect box;  // samples, clipped to the view
};

// Every vertex in sample space: fixed point for the edge functions, float for interpolation.
// Into `screen`, reused from view to view (every element is written).
void ProjectVertices(const Mesh& mesh, const Camera& camera, int ss, std::vector<ScreenVertex>& screen);

// A face's opacity: its body's, or an imported material's alpha.
float FaceOpacity(const Asset3D& asset, int f);
// Whether face f's body fades (BodyTexture::fades): blended by its texels' alpha, a clear face.
bool FaceFades(const Asset3D& asset, int f);

// The faces a view can see, in face order, each with its slot (the index here): front-facing
// (our meshes are closed, faces counter-clockwise from outside, which is positive area in image
// coordinates, y down), on screen. Imported meshes need not be closed or consistently wound: no
// culling there, the z-buffer decides. See-through faces (opacity < 0.98) are blended over the
// nearest opaque one in a second pass.
struct VisibleFaces {
  std::vector<int> face;                   // slot -> mesh face
  std::vector<TriangleSetup> triangle;     // slot -> its edge functions and box
  std::vector<uint8_t> clear;              // slot -> see-through
};

// Into `out`, whose storage is reused from view to view.
void SelectVisibleFaces(const Asset3D& asset, const std::vector<ScreenVertex>& screen, int n, VisibleFaces& out);

// The view cut into square tiles of `tile` samples; per tile, the slots whose box touches it,
// ascending, so depth ties resolve in face order exactly as without tiles.
struct TileBins {
  int tile = 0, columns = 0, rows = 0;
  std::vector<int> start;  // per tile (row-major), + 1 at the end: its range in `slots`
  std::vector<int> slots;
  std::vector<int> cursor;  // BinFaces' scratch
  cv::Rect Rect(int t, int n) const {
    return cv::Rect((t % columns) * tile, (t / columns) * tile, tile, tile) & cv::Rect(0, 0, n, n);
  }
};

// Into `bins`, whose storage is reused from view to view.
void BinFaces(const VisibleFaces& faces, int n, int tile, TileBins& bins);

// The two surfaces a sample can show, for one tile: the nearest opaque face, and the nearest
// see-through face in front of it (one layer of blending; only filled where the tile has any).
struct TileLayers {
  TileBuffer opaque, clear;
  bool any_clear = false;
};

// Rasterizes tile `t` of `bins` into `layers`: the opaque faces, then (where the tile has any) the
// see-through ones in front of them. With `words` (SurfaceReader::Words, views with nothing
// see-through), the opaque layer holds each face's word instead of its slot.
void RasterizeTile(const TileBins& bins, int t, int n, const VisibleFaces& visible, const int* words,
                   TileLayers& layers);

// RasterKernel::kAuto on a CPU with AVX2 (asked once): the eight-sample kernels.
bool UseAvx2Kernel();

}  // namespace svg360::raster
