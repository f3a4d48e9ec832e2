// A family held in memory rather than streamed to a folder (the Python module's make_family):
// every stage's results with the renders kept, each view's SVG text and the manifest; written to
// a folder on demand, with the same bytes `svg360 run` writes.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "svg360/pipeline/pipeline.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {

struct FamilyInMemory {
  std::filesystem::path input;  // as the manifest and options.json name it
  RunOptions options;
  StageResults results;          // renders kept: RGBA, part ids and depth per view
  SvgSize svg_size;              // the views' root width and height
  std::vector<std::string> svgs;  // views/NNN_yawYYY_pitch±PP.svg, by view index
  nlohmann::json manifest;       // manifest.json
};

// Runs every stage on the SVG file `source` (as RunStages), holding what they made. `input` is
// the name the manifest gives the input (`source` when empty: an SVG given as text is read from a
// temporary file but keeps its own name). Throws InputError for bad input or options.
FamilyInMemory MakeFamilyInMemory(const std::filesystem::path& source, const RunOptions& options,
                                  const std::filesystem::path& input = {});

// Writes the family into `output` atomically, as RunPipeline does (views, the --export-* files
// its options name, manifest, viewer page, contact sheet, options.json). InputError when `output`
// exists and `force` is false.
void WriteFamilyInMemory(const FamilyInMemory& family, const std::filesystem::path& output, bool force);

}  // namespace svg360
