// Bring your own 3D (SVG360 §3.1 with the lifting done elsewhere): a 3D Gaussian PLY as TRELLIS
// or the INRIA 3DGS code writes it, a mesh (OBJ, glTF/GLB) or a folder of rendered views with
// cameras. The input SVG is still given: it supplies the key frame's parts and the palette, and
// the asset is aligned to it.
//
//   ply:FILE    3D Gaussians, splatted on the CPU (render/splat.h);
//   mesh:FILE   .obj (tinyobjloader; Kd, map_Kd, vertex colours) or .gltf/.glb (tinygltf;
//               baseColorFactor, baseColorTexture, COLOR_0), rasterized;
//   views:DIR   PNG views + cameras.json (optional depth PNGs); nothing is rendered.
// Part ids: a PLY's integer `part` property, or mesh materials named "part-ID" after the input's
// part ids (what our own exports write); otherwise the asset is unlabelled and propagation
// (segment/) supplies them.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "svg360/import/gaussian_ply_reader.h"
#include "svg360/render/view_render.h"
#include "svg360/svg/drawing.h"

namespace svg360 {

enum class LifterKind { kInflate, kPly, kMesh, kViews };
struct LifterSpec {
  LifterKind kind = LifterKind::kInflate;
  std::filesystem::path path;
};
// "inflate" | "ply:FILE" | "mesh:FILE" | "views:DIR". Throws InputError.
LifterSpec ParseLifter(const std::string& text);
std::string ToString(const LifterSpec& spec);

struct ImportOptions {
  // Axes of a Gaussian PLY (see PlyAxes); default detect (ours, else TRELLIS).
  PlyAxes axes = PlyAxes::kDetect;
  // Search the 24 rotations made of axis flips and quarter turns for the one whose yaw-0
  // silhouette best matches the input's alpha (default on); off keeps the file's axes.
  bool align = true;
  // The yaw (degrees) the drawing shows the asset from: 0 (default) a front drawing; 30 a
  // three-quarter drawing, whose views turn about it (view k of the family sees the asset from
  // its yaw + 30). Each candidate rotation is turned by it before its silhouette is compared.
  // Files svg360 wrote are in their drawing's frame already and are not turned.
  double drawing_yaw = 0;
  // Side of the silhouettes compared while aligning, pixels (default 128).
  int align_size = 128;
  // Warn when the best yaw-0 silhouette IoU against the input is below this (default 0.8).
  double warn_iou = 0.8;
  // Files svg360 wrote (PLY `comment svg360`, GLB generator "svg360", OBJ "# svg360" header)
  // are already in our object units and axes: keep them as they are, only measure the IoU
  // (default on; off treats them like any other file).
  bool trust_own_frame = true;
  void Check() const;
};

struct AlignmentReport {
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();  // file axes -> object axes
  std::string rotation_name = "identity";
  double iou = 0;        // yaw-0 silhouette IoU against the input alpha (at the input's size)
  bool own_frame = false;  // a file svg360 wrote, kept in its own frame
  double scale = 1;      // object units per normalised unit
  std::vector<double> candidate_ious;  // per rotation tried, in order
  bool low_iou = false;  // iou < warn_iou
  nlohmann::json ToJson() const;
};

struct ImportReport {
  LifterSpec lifter;
  std::string kind;  // "gaussians" | "mesh" | "views"
  size_t gaussians = 0, vertices = 0, faces = 0, materials = 0;
  PlyReport ply;
  bool has_labels = false;
  std::string labels_reason;
  AlignmentReport alignment;
  nlohmann::json ToJson() const;
};

// Reads an OBJ or glTF/GLB mesh in its own axes (y up, as both formats define). Throws
// InputError naming the file for anything unreadable or inconsistent (out-of-range indices,
// accessors past their buffers, non-triangle primitives only, no faces).
// `written_by_svg360` (optional) tells whether our exporter wrote the file.
Asset3D ReadMeshAsset(const std::filesystem::path& path, bool* written_by_svg360 = nullptr);

// Files an asset names (an OBJ's mtllib and textures, a glTF's buffer and image URIs, a views
// folder's PNGs) are read only when they are regular files of at most 1 GiB: a stranger's file
// naming /dev/zero, a FIFO or a huge file fails with a message instead of hanging or
// exhausting memory. `why` (optional) gets "PATH is not a regular file" or similar.
bool IsReadableReferencedFile(const std::filesystem::path& path, std::string* why);

// Loads a ply: or mesh: lifter's asset, maps its part names/labels onto the drawing's parts,
// normalises it into the unit cube, aligns it with the drawing (ImportOptions::align) and puts
// it into object units so that view (0, 0) overlays the input. The frame is left to FitFrame.
Asset3D ImportAsset(const LifterSpec& spec, const Drawing& drawing, const ImportOptions& options, ImportReport* report);

// A folder of views. cameras.json:
//   {"views": [{"file": "000.png", "yaw": 0, "pitch": 0, "depth": "000_depth.png"}, ...],
//    "scale": px per object unit, "center": [x, y],          (optional: else from view 0's
//                                                            silhouette against the input)
//    "depth_range_px": [near, far]}                          (with depth PNGs)
// Views are square PNGs of one size, RGBA with a transparent background; view (0, 0) must be
// present and comes first. Cameras are orthographic (../shared/DESIGN.md), orbiting the origin.
// Depth PNGs are 16-bit: 0 = background, v > 0 is near + (v - 1) / 65534 * (far - near)
// pixels along the viewing direction from the plane through the orbit centre (smaller =
// closer; negative = in front of that plane), so depth does not depend on the object units.
struct ImportedViews {
  std::vector<ViewAngle> views;
  std::vector<ViewRender> renders;  // rgba (+ depth), labels = 1 where covered
  bool has_depth = false;
  bool has_frame = false;  // scale and center came from cameras.json
  double scale = 0;
  Eigen::Vector2d center{0, 0};
  int size = 0;
};
ImportedViews ReadViewsFolder(const std::filesystem::path& dir);
// Writes renders (rgba + depth) as such a folder, with our cameras' scale and centre.
void WriteViewsFolder(const std::filesystem::path& dir, const std::vector<ViewRender>& renders, double scale,
                      const Eigen::Vector2d& center);
// An asset frame for imported views: size, scale, center and input_center such that the input
// maps onto view 0 (from cameras.json's frame when given, else the silhouettes' boxes).
Asset3D ViewsFrame(const ImportedViews& views, const Drawing& drawing, AlignmentReport* report);

}  // namespace svg360
