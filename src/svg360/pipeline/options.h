// All options of one `svg360 run`, one struct per stage, each with documented defaults and a
// Check(). The resolved options are written next to every output as options.json.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "svg360/camera/camera.h"
#include "svg360/import/import.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/pipeline/animation.h"
#include "svg360/pipeline/lottie.h"
#include "svg360/lines/lines.h"
#include "svg360/refine/refine.h"
#include "svg360/render/rasterizer.h"
#include "svg360/segment/segment.h"
#include "svg360/vectorize/vectorize.h"
#include "svg360/svg/drawing.h"

namespace svg360 {

struct OutputOptions {
  // Write every rendered view as rasters/NNN_yawYYY_pitch±PP.png.
  bool keep_rasters = false;
  // Also write the lifted asset: FILE.obj (+ .mtl) and/or an INRIA 3DGS PLY with a `part` field.
  std::filesystem::path export_mesh, export_gaussians;
  // Gaussians in --export-gaussians (default 200000; spread over the surface).
  size_t export_gaussians_count = 200000;
  // Also write every view as a views:DIR folder (RGBA + depth PNGs + cameras.json).
  std::filesystem::path export_views;
  // Also write the views of the sprite_pitch ring as a sprite sheet: FILE.png (the atlas) and
  // FILE.json (TexturePacker JSON hash, frames yaw000, yaw015, ...). Default pitch 0.
  std::filesystem::path export_sprites;
  double sprite_pitch = 0;
  // Also write the views of the animation_pitch ring (default 0) as a looping animated GIF
  // and/or a lossless animated WebP, at animation.fps, transparent or over animation.background.
  std::filesystem::path export_gif, export_webp;
  double animation_pitch = 0;
  AnimationOptions animation;
  // Also write the views of the lottie_pitch ring (default 0) as one Lottie animation
  // (FILE.json): a frame per view at lottie.fps, each part a named shape layer.
  std::filesystem::path export_lottie;
  double lottie_pitch = 0;
  LottieOptions lottie;
  // Replace an existing output folder.
  bool force = false;
};

struct RunOptions {
  InputOptions input;
  // Fills or line icons (--style): a drawing mostly of strokes takes the line path (lines/lines.h).
  LineOptions lines;
  // Camera grid: "default" (51 views), "yaw=A:B:S,pitch=C:D:S" or "Y/P;Y/P;...".
  std::string grid = "default";
  // Most views a grid may have (default 1000).
  int max_views = 1000;
  // Where the 3D comes from: "inflate" (the built-in lifter, default), "ply:FILE" (3D
  // Gaussians), "mesh:FILE" (.obj/.gltf/.glb) or "views:DIR" (rendered views + cameras.json).
  std::string lifter = "inflate";
  ImportOptions import;
  InflateOptions lift;
  // View frame: canvas (default: the input's scale and user units on its canvas grown just
  // enough that no view is clipped, so view 0 overlays the input exactly), fit (the input's
  // canvas, shrunk until the asset's bounding sphere fits) or input (the input's canvas and
  // scale; other views may be cut at the border).
  FrameMode frame = FrameMode::kCanvas;
  RenderOptions render;
  // Part ids per view: the asset's own labels (default), or propagated from view 0 (SVG360 §3.2).
  SegmentOptions segment;
  // False: segment.mode is the default, so an asset without part labels switches it from
  // labels to spatial; true (the user chose it): such an asset is refused with labels.
  bool segmentation_chosen = false;
  VectorizeOptions vectorize;
  RefineOptions refine;
  OutputOptions output;
  // Most memory the run may plan to use (layers, render buffers, kept views), in bytes; a run
  // that would need more is refused before it starts the work. Default 8 GiB.
  size_t max_memory = size_t{8} << 30;
  // Bytes the per-view stage plans to hold with `threads` workers for `views` views of
  // view_size x view_size pixels (see max_memory).
  size_t PlannedViewBytes(int views, int threads, int view_size) const;
  // InputError when that is over max_memory. Check() tests the input's size; the pipeline
  // tests again once the frame has grown the canvas.
  void CheckMemory(int views, int view_size) const;

  // The `svg360 run` flags these options were parsed from, in the order the options are
  // registered (exports left out): what `svg360 edit --depth/--shape/--flat` lifts the stored
  // input again with. Empty for options made in code.
  std::vector<std::string> flags;

  // Worker threads; 0 = all cores. Outputs are byte-identical whatever the count.
  int threads = 0;
  // Where every stage dumps its intermediates (PNG/JSON) for a person to look at; empty = none.
  std::filesystem::path debug_dir;

  void Check() const;
  nlohmann::json ToJson() const;
};

}  // namespace svg360
