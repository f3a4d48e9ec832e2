// Asset3D: what every lifter produces and the renderer consumes — a closed triangle mesh whose
// faces carry a body, and per body a front and a back texture (colour + part id per texel).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/camera/camera.h"
#include "svg360/svg/canvas.h"
#include "svg360/util/enum_names.h"

namespace svg360 {

struct BodyTexture {
  int part_label = 0;  // the body's own part label (1-based, as in the part table)
  cv::Rect roi;        // texture area in input-raster pixels
  cv::Mat front_rgba;  // roi-sized straight RGBA (colour bled outward past the silhouette)
  cv::Mat back_rgba;
  cv::Mat front_labels;  // roi-sized CV_16U: the part each texel shows (body or one of its decals)
  cv::Mat back_labels;
  // Where the body carries see-through decals (IsSeeThrough, svg/drawing.h): the part each
  // texel shows with those decals taken away, so a part under one is traced whole under it
  // (issue 40 §3). Empty when it carries none.
  cv::Mat front_under_labels, back_under_labels;
  float opacity = 1.f;  // < 1: the body is see-through (blended by the renderer)
  // Its part fades (Part::fades: a glow): the renderer blends its texels by their own alpha,
  // and its texture is what it is painted over with it on top.
  bool fades = false;
};

// The material of an imported mesh (OBJ/glTF): base colour, optionally times a texture and the
// vertex colours, and the part it belongs to when the file names one (0 = unknown).
struct MeshMaterial {
  std::string name;
  cv::Vec4f base_color{1, 1, 1, 1};  // straight RGBA, 0..1
  cv::Mat texture;                   // CV_8UC4 straight RGBA, or empty
  bool nearest_filter = false;       // sample the texture nearest (else bilinear), wrapping
  // glTF: base colour and vertex colours are linear light (the texture is sRGB), so they are
  // multiplied in linear light; OBJ's Kd and vertex colours are taken as display (sRGB) values.
  bool linear_factors = false;
  int part_label = 0;
};

struct Mesh {
  std::vector<Eigen::Vector3f> positions;  // object units (../shared/DESIGN.md conventions)
  std::vector<Eigen::Vector2f> uvs;        // continuous input-raster pixel coordinates
  std::vector<Eigen::Vector3i> faces;      // counter-clockwise seen from outside
  std::vector<int> face_body;              // index into Asset3D::bodies
  std::vector<uint8_t> face_back;          // 1 = samples the back texture
  // Imported meshes only (Asset3D::bodies empty): per face its material, and per vertex a
  // texture coordinate (0..1, v down as in glTF) and an RGBA colour (empty = white).
  std::vector<int> face_material;
  std::vector<Eigen::Vector2f> texcoords;
  std::vector<Eigen::Vector4f> colors;

  // Edges used by a number of faces other than two (0 for a closed, watertight mesh).
  int64_t CountNonManifoldEdges() const;
};

// 3D Gaussians (SVG360 §3.1's representation; the INRIA 3DGS parameterisation), in object units.
struct GaussianCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> scales;       // standard deviations along the local axes (exp of the PLY's log)
  std::vector<Eigen::Quaternionf> rotations;  // unit quaternions, local -> object
  std::vector<float> opacities;              // 0..1 (sigmoid of the PLY's logit)
  // Spherical harmonics per Gaussian: (degree+1)^2 coefficients per channel, stored as
  // coefficient-major RGB triples (sh[g * count + k] = the k-th coefficient's RGB).
  int sh_degree = 0;
  std::vector<Eigen::Vector3f> sh;
  // The SH were fitted in another frame: direction_in_sh_frame = sh_frame * direction_in_object.
  Eigen::Matrix3f sh_frame = Eigen::Matrix3f::Identity();
  std::vector<uint16_t> labels;  // part label per Gaussian, or empty (no labels)

  size_t size() const { return positions.size(); }
  int ShCount() const { return (sh_degree + 1) * (sh_degree + 1); }
  // Applies p -> rotation * p * scale + offset to every Gaussian (orientation, size and the
  // SH frame follow).
  void Transform(const Eigen::Matrix3f& rotation, float scale, const Eigen::Vector3f& offset);
};

struct Asset3D {
  Mesh mesh;
  std::vector<BodyTexture> bodies;  // the inflated lifter's textures; empty for imported meshes
  std::vector<MeshMaterial> materials;  // imported meshes
  GaussianCloud gaussians;  // an imported Gaussian asset (then the mesh is empty)
  int size = 0;              // input raster side (pixels)
  // The view frame, one for all views: every view is view_size x view_size pixels, with
  // `scale` pixels per object unit and the object origin at image position `center`.
  // FitFrame() sets them; initially they overlay the input raster exactly.
  int view_size = 0;
  double scale = 0;
  Eigen::Vector2d center{0, 0};
  // Input-raster position of the object origin (the drawing's bounding-box centre).
  Eigen::Vector2d input_center{0, 0};
  bool has_labels = true;    // texels carry true part ids (false for imported assets)
  // The opacity of each part by label (index 0 unused), from the lifter's part table: a texel of
  // a see-through body shows its own part's opacity (an opaque decal on a glass is opaque; issue
  // 40 §1). Empty: every texel takes its face's opacity.
  std::vector<float> part_opacity;
  double bounding_radius = 0;  // max distance of a vertex from the origin, object units
};

// True when a body carries see-through decals (BodyTexture::front_under_labels) or fades.
bool HasSeeThroughParts(const Asset3D& asset);
// The asset with every body's texel labels replaced by its under-labels where it has them, and
// the bodies that fade drawing nothing: its renders' part ids are what lies under the
// see-through parts. Shares the textures' pixels.
Asset3D UnderSeeThroughParts(const Asset3D& asset);

enum class FrameMode {
  // The input's scale and position on the input's canvas grown evenly about its centre, just
  // enough that the asset fits every view of the grid: view (0, 0) overlays the input exactly
  // and no view is clipped (issue 17 §1).
  kCanvas,
  kFit,    // the input's canvas; shrink (never enlarge) so the bounding sphere fits, centred
  kInput,  // the input's canvas, scale and position: clipped where the asset leaves it
};
inline constexpr EnumNames<FrameMode, 3> kFrameModeNames{{{FrameMode::kCanvas, "canvas"}, {FrameMode::kFit, "fit"}, {FrameMode::kInput, "input"}}};
inline std::string ToString(FrameMode value) { return NameOf(kFrameModeNames, value); }

// The input's canvas mapping moved into the asset's view frame: rendering the input SVG with it
// gives the reference that view (0, 0) must reproduce.
CanvasTransform ViewFrameTransform(const CanvasTransform& input, const Asset3D& asset);

// What kind of geometry an asset holds.
bool IsGaussianAsset(const Asset3D& asset);
// Max distance of a vertex (or Gaussian centre plus 3 sigma) from the origin, object units.
double BoundingRadius(const Asset3D& asset);

// Sets asset.view_size, asset.scale and asset.center for `mode`; kCanvas grows the canvas to fit
// the asset as seen from every one of `views` (at most to kMaxViewSize).
void FitFrame(Asset3D& asset, FrameMode mode, const std::vector<ViewAngle>& views = {});
constexpr int kMaxViewSize = 8192;

// Half the side, in pixels, of the smallest square about a fixed image point that holds the
// asset's projection in every one of `views`, at `scale` pixels per object unit and with the
// object origin's image `origin_from_centre` away from that point.
double ProjectedHalfExtent(const Asset3D& asset, const std::vector<ViewAngle>& views, double scale,
                           const Eigen::Vector2d& origin_from_centre);

}  // namespace svg360
