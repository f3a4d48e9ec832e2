// The page's downloads of a family's current revision: the whole folder as a zip (libzip), its
// sprite sheet as the views draw it now (`svg360 sprites`), and its lifted mesh as GLB (the lift
// run again from the folder's stored input and flags with --export-mesh; the mesh keeps the
// input's colours: colour edits are in the SVGs, not in the GLB).
#pragma once

#include <filesystem>
#include <string>

namespace svg360::serve {

struct Download {
  std::string bytes;
  std::string error;  // "" when made
};

// `what`: family.zip | sprites.png | sprites.json | model.glb. `stem` names the zip's top folder;
// `scratch` is where the work happens (a private folder under it, removed after).
Download MakeDownload(const std::string& what, const std::filesystem::path& folder, const std::string& stem,
                      const std::filesystem::path& scratch, const std::string& executable);

// The folder's files (sorted, relative paths under `top/`) as a zip archive.
std::string ZipFolder(const std::filesystem::path& folder, const std::string& top, const std::filesystem::path& scratch);

}  // namespace svg360::serve
