#include "svg360/exe/run_flags.h"

#include <memory>
#include <optional>

#include "svg360/color/color.h"
#include "svg360/util/error.h"
#include "svg360/util/text.h"

namespace svg360::cli {

// Registers the options of the input stage on `cmd`.
void AddInputOptions(CLI::App& cmd, InputOptions& input, std::string& parts) {
  cmd.add_option("--size", input.size, "raster side in pixels (longest canvas side)")->capture_default_str();
  cmd.add_option("--parts", parts, "part granularity: elements | groups")->capture_default_str();
  cmd.add_option("--max-file-bytes", input.load.max_file_bytes, "refuse larger input files")->capture_default_str();
  cmd.add_option("--max-elements", input.load.max_elements, "refuse files with more elements")->capture_default_str();
  cmd.add_option("--max-depth", input.load.max_depth, "refuse deeper element nesting")->capture_default_str();
  cmd.add_option("--max-expanded", input.load.max_expanded_elements, "refuse files whose <use> expansion is larger")
      ->capture_default_str();
}

namespace {

// What `svg360 run`'s flags parse into before ResolveRunOptions checks them.
struct RunFlags {
  std::string parts = "elements", back = "mirror", shading = "flat", frame = "canvas";
  std::string export_mesh, export_gaussians, export_views, export_sprites, export_gif, export_webp, export_lottie, background, segmentation = "labels", memory_read = "auto", shape = "auto";
  std::string depth_model = "object", style = "auto";
  std::string axes = "detect", splat_filter = "auto";
  bool keep_file_axes = false;
  double drawing_yaw = 0;
  std::vector<std::string> part_shapes, part_depths;
  RunOptions options;
};

// The input, its style, the grid and limits, and where the 3D comes from.
void AddSourceFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  AddInputOptions(cmd, o.input, flags.parts);
  cmd.add_option("--style", flags.style,
                 "auto (lines when most of the ink is stroke) | fills | lines (line icons: strokes in, stroked "
                 "centre lines out)")
      ->capture_default_str();
  cmd.add_option("--crease-degrees", o.lines.crease_degrees, "lines: draw a crease where the surface turns more (0 = none)")
      ->capture_default_str();
  cmd.add_option("--grid", o.grid, "views: default (51) | yaw=A:B:S,pitch=C:D:S | Y/P;Y/P;...")->capture_default_str();
  cmd.add_option("--max-views", o.max_views, "refuse grids with more views")->capture_default_str();
  cmd.add_option("--max-memory", o.max_memory, "refuse runs that plan to use more bytes")->capture_default_str();
  cmd.add_option("--lifter", o.lifter,
                 "where the 3D comes from: inflate (built in) | ply:FILE (3D Gaussians, e.g. TRELLIS) | mesh:FILE "
                 "(.obj/.gltf/.glb) | views:DIR (PNG views + cameras.json)")
      ->capture_default_str();
  cmd.add_option("--axes", flags.axes, "ply: axes: detect (ours, else trellis) | trellis | inria (x right, y up, z to viewer)")
      ->capture_default_str();
  cmd.add_flag("--keep-file-axes", flags.keep_file_axes,
               "ply:/mesh: do not search the 24 axis rotations for the best match with the input");
  cmd.add_option("--drawing-yaw", flags.drawing_yaw,
                 "the drawing shows its object from this yaw (degrees; 30: a three-quarter drawing): the lift unfolds and "
                 "turns it, ply:/mesh: the asset is turned")
      ->capture_default_str();
}

// The built-in lift's mesh: limits, inflation, decals, grid, merging, backs.
void AddLiftFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  cmd.add_option("--max-triangles", o.lift.max_triangles, "refuse lifted meshes with more triangles")
      ->capture_default_str();
  cmd.add_option("--depth", o.lift.depth, "inflation kappa (1 = disks become hemispheres)")->capture_default_str();
  cmd.add_option("--max-thickness", o.lift.max_half_thickness, "soft cap of half thickness / drawing size")
      ->capture_default_str();
  cmd.add_option("--decal-inside", o.lift.decal_inside, "a part this much inside an earlier one is a decal")
      ->capture_default_str();
  cmd.add_option("--grid-px", o.lift.grid_px, "lift grid spacing in pixels, 0 = size/256")->capture_default_str();
  cmd.add_option("--merge-tolerance", o.lift.merge_tolerance_px,
                 "lift mesh: depth error in pixels up to which flat grid cells merge into larger triangles, 0 = none")
      ->capture_default_str();
  cmd.add_option("--back", flags.back, "back of bodies: mirror | base")->capture_default_str();
}

// The views: frame, supersampling, shading, the splat filter.
void AddViewFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  cmd.add_option("--frame", flags.frame, "view frame: canvas (the input's canvas, grown so no view is clipped) | fit (shrunk to fit the input's canvas) | input (the input's canvas, clipped)")
      ->capture_default_str();
  cmd.add_option("--supersample", o.render.supersample, "render samples per pixel side")->capture_default_str();
  cmd.add_option("--shading", flags.shading, "flat | toon")->capture_default_str();
  cmd.add_option("--splat-filter", flags.splat_filter,
                 "ply: 2D filter: auto (antialiased for our exports, else reference) | reference (0.3 px^2, as 3DGS) | "
                 "antialiased (mass-preserving, Mip-Splatting)")
      ->capture_default_str();
}

// Tracing (potrace, colour layers) and refinement.
void AddTraceFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  cmd.add_option("--turdsize", o.vectorize.trace.turdsize, "potrace: drop speckles up to this many pixels")
      ->capture_default_str();
  cmd.add_option("--alphamax", o.vectorize.trace.alphamax, "potrace corner threshold (0 = polygons)")->capture_default_str();
  cmd.add_option("--opttolerance", o.vectorize.trace.opttolerance, "potrace curve optimisation tolerance")
      ->capture_default_str();
  cmd.add_option("--precision", o.vectorize.trace.precision, "decimals of output coordinates")->capture_default_str();
  cmd.add_option("--max-layers", o.vectorize.max_layers, "most colour layers per part")->capture_default_str();
  cmd.add_option("--layer-delta-e", o.vectorize.layer_delta_e, "CIEDE2000 a pixel may be from its layer colour")
      ->capture_default_str();
  cmd.add_option("--gradient-max-layers", o.vectorize.gradient_max_layers, "most colour layers of a part filled with a gradient")
      ->capture_default_str();
  cmd.add_option("--gradient-layer-delta-e", o.vectorize.gradient_layer_delta_e,
                 "CIEDE2000 a pixel of a gradient part may be from its layer colour")
      ->capture_default_str();
  cmd.add_flag("!--gradient-bands", o.vectorize.svg_gradients,
               "draw gradient fills as bands of flat colour, not as SVG gradients");
  cmd.add_option("--gradient-fit-delta-e", o.vectorize.gradient_fit_delta_e,
                 "how far (mean CIEDE2000) a view's SVG gradient may be from the lift's colours; past it, bands")
      ->capture_default_str();
  cmd.add_option("--image-fit-px", o.vectorize.image_fit_px,
                 "how far (mean input pixels) a view may be from affine over an embedded image to draw it as the image")
      ->capture_default_str();
  cmd.add_option("--min-area", o.refine.min_area, "drop subpaths below this many pixels (0 = auto)")->capture_default_str();
  cmd.add_option("--palette-delta-e", o.refine.palette_delta_e, "snap colours closer than this to the input palette")
      ->capture_default_str();
}

// The lift's shape priors: whole object and per part.
void AddShapeFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  cmd.add_option("--shape", flags.shape, "shape prior: auto | inflate | revolve (round about the vertical axis) | extrude (slab; a box in the object model) | round (union of inscribed balls)")
      ->capture_default_str();
  cmd.add_option("--depth-model", flags.depth_model,
                 "object (one surface over the whole silhouette, parts share its depth) | parts (each body inflated "
                 "on its own, stacked by paint order)")
      ->capture_default_str();
  cmd.add_flag("!--no-depth-prior", o.lift.depth_prior,
               "no depth from the drawing's name (<title>, aria-label, file name; a table fitted on the corpus)");
  cmd.add_flag("!--no-far-side-twins", o.lift.far_side_twins,
               "object model, profiles: do not twin legs on the far side (nor revolve a profile on one stalk)");
  cmd.add_option("--box-depth", o.lift.box_depth, "object model, extrude: box depth / (width^(1-e) x height^e) of the silhouette")
      ->capture_default_str();
  cmd.add_option("--box-depth-height-weight", o.lift.box_depth_height_weight,
                 "object model, extrude seen from the front: e in box depth = box depth x width^(1-e) x height^e")
      ->capture_default_str();
  cmd.add_option("--seal-cracks", o.lift.seal_cracks_px,
                 "a box: gaps between two of the drawing's regions up to this wide (px at 512) sealed before the lift (0 = off)")
      ->capture_default_str();
  cmd.add_option("--box-bevel", o.lift.box_bevel, "object model, extrude: bevel width / box depth")->capture_default_str();
  cmd.add_option("--max-side-area", o.lift.max_side_area,
                 "object model, every shape but revolve: most area the side view may cover / the drawing's (0 = no cap)")
      ->capture_default_str();
  cmd.add_option("--profile-box-depth", o.lift.profile_box_depth,
                 "object model, extrude of a profile (a vehicle side-on): box depth / silhouette height")
      ->capture_default_str();
  cmd.add_option("--profile-box-bevel", o.lift.profile_box_bevel, "object model, that box's bevel / its depth")
      ->capture_default_str();
  cmd.add_option("--part-shape", flags.part_shapes, "per part: ID=inflate|revolve|extrude|round (repeatable)");
  cmd.add_option("--part-depth", flags.part_depths, "per part: ID=S, that body's thickness x S in (0, 8] (repeatable)");
  cmd.add_option("--part-flat", o.lift.flat_parts, "per part: ID is a sticker on the part under it (repeatable)");
  cmd.add_option("--depth-scale", o.lift.depth_scale, "the whole object's depth x S, in (0, 8]")->capture_default_str();
  cmd.add_option("--thickness", o.lift.thickness, "extrude: slab thickness / drawing size")->capture_default_str();
  cmd.add_option("--bevel", o.lift.bevel, "extrude: bevel width / thickness (0 = sharp)")->capture_default_str();
}

// Part ids per view and the propagation's memory; returns --segmentation (whether it was given decides what an unlabelled asset does).
CLI::Option* AddSegmentFlags(CLI::App& cmd, RunFlags& flags) {
  RunOptions& o = flags.options;
  CLI::Option* segmentation = cmd.add_option("--segmentation", flags.segmentation,
                 "part ids per view: labels (the asset's own; an asset without labels switches to spatial) | spatial "
                 "(propagated, SVG360 3.2) | tracking | auto | none")
      ->capture_default_str();
  cmd.add_option("--memory-read", flags.memory_read, "propagation read: auto | geometric (depth) | appearance | hull (depth carved from the silhouettes)")
      ->capture_default_str();
  cmd.add_option("--memory-views", o.segment.memory_views, "memory views per target view (k)")->capture_default_str();
  cmd.add_option("--memory-radius", o.segment.memory_radius_deg, "memory views lie within this angle (tau, degrees)")
      ->capture_default_str();
  return segmentation;
}

// Kept rasters, and (with_exports) the --export-* files, which name one file each.
void AddOutputFlags(CLI::App& cmd, RunFlags& flags, bool with_exports) {
  RunOptions& o = flags.options;
  cmd.add_flag("--keep-rasters", o.output.keep_rasters, "write rasters/NNN_yawYYY_pitch+PP.png for every view");
  if (with_exports) {
    cmd.add_option("--export-mesh", flags.export_mesh, "also write the lifted asset as FILE.obj (+ .mtl)");
    cmd.add_option("--export-gaussians", flags.export_gaussians, "also write it as a 3D Gaussian PLY (INRIA layout + part)");
    cmd.add_option("--export-gaussians-count", o.output.export_gaussians_count, "about this many Gaussians in that PLY")
        ->capture_default_str();
    cmd.add_option("--export-views", flags.export_views,
                   "also write every view as a views:DIR folder (RGBA + depth PNGs + cameras.json)");
    cmd.add_option("--export-sprites", flags.export_sprites,
                   "also write one pitch ring as a sprite sheet: FILE.png + FILE.json (TexturePacker JSON hash: "
                   "Phaser, PixiJS, Godot)");
    cmd.add_option("--sprite-pitch", o.output.sprite_pitch, "the ring --export-sprites packs")->capture_default_str();
    cmd.add_option("--export-gif", flags.export_gif, "also write one pitch ring as a looping animated GIF");
    cmd.add_option("--export-webp", flags.export_webp, "also write one pitch ring as a looping animated WebP (lossless)");
    cmd.add_option("--animation-pitch", o.output.animation_pitch, "the ring --export-gif/--export-webp animate")
        ->capture_default_str();
    cmd.add_option("--animation-fps", o.output.animation.fps, "frames per second of those animations")->capture_default_str();
    cmd.add_option("--background", flags.background, "CSS colour the animations are composited over (default: transparent)");
    cmd.add_option("--export-lottie", flags.export_lottie,
                   "also write one pitch ring as a Lottie animation (FILE.json): a frame per view, a shape layer per part");
    cmd.add_option("--lottie-pitch", o.output.lottie_pitch, "the ring --export-lottie animates")->capture_default_str();
    cmd.add_option("--lottie-fps", o.output.lottie.fps, "frames per second of the Lottie animation")->capture_default_str();
  }
}

// The parsed flags as checked RunOptions (InputError on a bad value).
// "ID=S" of --part-depth.
std::pair<std::string, double> ParsePartDepth(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--part-depth: expected ID=S, got '" + spec + "'");
  const std::string number = spec.substr(eq + 1);
  size_t used = 0;
  const double scale = LeadingNumber(number, used);
  if (used == 0 || used != number.size()) throw InputError("--part-depth: '" + number + "' is not a number (" + spec + ")");
  return {spec.substr(0, eq), scale};
}

RunOptions ResolveRunOptions(const RunFlags& flags, bool segmentation_chosen, const GlobalOptions& global) {
  RunOptions options = flags.options;  // a copy: resolve may be called more than once
  options.segmentation_chosen = segmentation_chosen;
  options.import.axes = ValueNamed(kPlyAxesNames, flags.axes, "--axes");
  options.import.align = !flags.keep_file_axes;
  options.import.drawing_yaw = flags.drawing_yaw;
  options.lift.drawing_yaw = flags.drawing_yaw;
  options.output.export_views = flags.export_views;
  options.output.export_sprites = flags.export_sprites;
  options.output.export_gif = flags.export_gif;
  options.output.export_webp = flags.export_webp;
  options.output.export_lottie = flags.export_lottie;
  if (!flags.background.empty()) {
    const std::optional<CssColor> color = ParseCssColor(flags.background);
    if (!color) throw InputError("--background: '" + flags.background + "' is not a CSS colour");
    options.output.animation.background = color->rgb;
  }
  options.input.parts = ValueNamed(kPartModeNames, flags.parts, "--parts");
  options.lines.style = ValueNamed(kDrawingStyleNames, flags.style, "--style");
  options.lift.back = ValueNamed(kBackModeNames, flags.back, "--back");
  options.render.shading = ValueNamed(kShadingNames, flags.shading, "--shading");
  options.render.splat_filter = ValueNamed(kSplatFilterNames, flags.splat_filter, "--splat-filter");
  options.frame = ValueNamed(kFrameModeNames, flags.frame, "--frame");
  options.segment.mode = ValueNamed(kSegmentationModeNames, flags.segmentation, "--segmentation");
  options.lift.shape = ValueNamed(kShapePriorNames, flags.shape, "--shape");
  options.lift.depth_model = ValueNamed(kDepthModelNames, flags.depth_model, "--depth-model");
  for (const std::string& spec : flags.part_shapes) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--part-shape: expected ID=SHAPE, got '" + spec + "'");
    options.lift.part_shapes.push_back({spec.substr(0, eq), ValueNamed(kShapePriorNames, spec.substr(eq + 1), "--part-shape " + spec)});
  }
  for (const std::string& spec : flags.part_depths) options.lift.part_depths.push_back(ParsePartDepth(spec));
  options.segment.read = ValueNamed(kMemoryReadNames, flags.memory_read, "--memory-read");
  options.output.export_mesh = flags.export_mesh;
  options.output.export_gaussians = flags.export_gaussians;
  options.threads = global.threads;
  options.debug_dir = global.debug_dir;
  options.Check();
  return options;
}

}  // namespace

RunOptionSet AddRunOptions(CLI::App& cmd, const GlobalOptions& global, bool with_exports) {
  auto flags = std::make_shared<RunFlags>();
  const size_t first_option = cmd.get_options().size();
  AddSourceFlags(cmd, *flags);
  AddLiftFlags(cmd, *flags);
  AddViewFlags(cmd, *flags);
  AddTraceFlags(cmd, *flags);
  AddShapeFlags(cmd, *flags);
  CLI::Option* segmentation = AddSegmentFlags(cmd, *flags);
  AddOutputFlags(cmd, *flags, with_exports);
  RunOptionSet set;
  for (size_t i = first_option; i < cmd.get_options().size(); ++i) set.options.push_back(cmd.get_options()[i]);
  // Resolve may be called more than once (batch resolves per item).
  set.resolve = [flags, segmentation, &global, given = set.options]() {
    RunOptions options = ResolveRunOptions(*flags, segmentation->count() > 0, global);
    options.flags = GivenRunFlags(given);
    return options;
  };
  return set;
}

std::vector<std::string> GivenRunFlags(const std::vector<CLI::Option*>& options) {
  std::vector<std::string> args;
  for (const CLI::Option* option : options) {
    if (option->count() == 0 || option->get_lnames().empty()) continue;
    const std::string& name = option->get_lnames().front();
    if (name.rfind("export-", 0) == 0) continue;
    if (option->get_type_size() == 0) {  // a flag
      args.push_back("--" + name);
      continue;
    }
    for (const std::string& value : option->results()) args.push_back("--" + name + "=" + value);
  }
  return args;
}

RunOptions ParseRunFlagList(const std::vector<std::string>& flags, const GlobalOptions& global, const std::string& context) {
  CLI::App app("svg360 run");
  const RunOptionSet set = AddRunOptions(app, global, /*with_exports=*/false);
  std::vector<std::string> reversed(flags.rbegin(), flags.rend());  // CLI11 parses a reversed vector
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InputError(context + ": " + e.what());
  }
  return set.resolve();
}


}  // namespace svg360::cli
