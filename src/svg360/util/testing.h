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
// Empty when SharedDataDir() / subset exists; else the message a test that needs it skips with.
std::string MissingSharedData(const std::string& subset);
// All *.svg files of shared/data/<subset> (dev or stress), sorted by name.
std::vector<std::filesystem::path> SharedSvgs(const std::string& subset);
// A fresh empty temporary folder for one test.
std::filesystem::path TempDir(const std::string& name);
// Writes `text` to `dir/name` and returns the path.
std::filesystem::path WriteText(const std::filesystem::path& dir, const std::string& name,
                                const std::string& text);

}  // namespace svg360::testing

// In a GoogleTest body: skip, saying what is missing, when the shared data's `subset` (dev,
// stress, lines, gt3d) is not beside the checkout.
#define SVG360_SKIP_WITHOUT_SHARED_DATA(subset)                                                       \
  if (const std::string svg360_missing = ::svg360::testing::MissingSharedData(subset); !svg360_missing.empty()) \
  GTEST_SKIP() << svg360_missing
