// Helpers for the tests of every stage.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace svg360::testing {

// The project root (from $SVG360_SOURCE_DIR, set by ctest; else the current folder).
std::filesystem::path SourceDir();
// $SVG360_SHARED_DATA, else ../shared/data relative to the project root.
std::filesystem::path SharedDataDir();
// All *.svg files of shared/data/<subset> (dev or stress), sorted by name.
std::vector<std::filesystem::path> SharedSvgs(const std::string& subset);
// A fresh empty temporary folder for one test.
std::filesystem::path TempDir(const std::string& name);
// Writes `text` to `dir/name` and returns the path.
std::filesystem::path WriteText(const std::filesystem::path& dir, const std::string& name,
                                const std::string& text);

}  // namespace svg360::testing
