// manifest.json, the family's table of contents: written by the pipeline (FamilyManifest) and read
// back by whatever works on an output folder (eval, edit, bench). Its fields are listed in
// docs/usage.md ("What run writes").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "svg360/pipeline/pipeline.h"

namespace svg360 {

// The manifest of a run: the input, the shared frame, the grid, the part table, `views` (one
// entry per view: index, yaw, pitch, file, paths, parts visible) and what the lift (or import)
// and the propagation decided.
nlohmann::json FamilyManifest(const std::filesystem::path& input, const StageResults& r, const RunOptions& options,
                              const nlohmann::json& views);

// OUT/manifest.json of an output folder. Throws InputError when it is missing or not JSON.
nlohmann::json ReadManifest(const std::filesystem::path& folder);

}  // namespace svg360
