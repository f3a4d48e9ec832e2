#include "svg360/pipeline/options.h"

#include "svg360/util/error.h"

namespace svg360 {

void RunOptions::Check() const {
  input.Check();
  lift.Check();
  render.Check();
  vectorize.Check();
  refine.Check();
  CheckOption(max_views >= 1 && max_views <= 100000, "--max-views", "must be 1 to 100000");
  ParseGrid(grid, max_views);  // throws on a bad spec
  CheckOption(threads >= 0 && threads <= 1024, "--threads", "must be between 0 (all cores) and 1024");
}

nlohmann::json RunOptions::ToJson() const {
  return {{"input",
           {{"size", input.size},
            {"parts", ToString(input.parts)},
            {"max_file_bytes", input.load.max_file_bytes},
            {"max_elements", input.load.max_elements},
            {"max_depth", input.load.max_depth},
            {"max_expanded_elements", input.load.max_expanded_elements}}},
          {"grid", grid},
          {"max_views", max_views},
          {"lift", lift.ToJson()},
          {"frame", ToString(frame)},
          {"render",
           {{"supersample", render.supersample},
            {"shading", ToString(render.shading)}}},
          {"vectorize",
           {{"turdsize", vectorize.trace.turdsize},
            {"alphamax", vectorize.trace.alphamax},
            {"opttolerance", vectorize.trace.opttolerance},
            {"precision", vectorize.trace.precision},
            {"max_layers", vectorize.max_layers},
            {"layer_delta_e", vectorize.layer_delta_e},
            {"overlap_px", vectorize.overlap_px}}},
          {"refine",
           {{"min_area", refine.min_area},
            {"min_area_resolved", refine.MinAreaFor(input.size)},
            {"palette_delta_e", refine.palette_delta_e},
            {"near_black_lightness", refine.near_black_lightness}}},
          {"output",
           {{"keep_rasters", output.keep_rasters},
            {"export_mesh", output.export_mesh.string()},
            {"export_gaussians", output.export_gaussians.string()}}},
          {"threads", threads}};
}

}  // namespace svg360
