#include "svg360/util/testing.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace fs = std::filesystem;

namespace svg360::testing {

fs::path SourceDir() {
  const char* env = std::getenv("SVG360_SOURCE_DIR");
  return env ? fs::path(env) : fs::current_path();
}

fs::path SharedDataDir() {
  if (const char* env = std::getenv("SVG360_SHARED_DATA")) return env;
  return SourceDir() / ".." / "shared" / "data";
}

std::string MissingSharedData(const std::string& subset) {
  const fs::path dir = SharedDataDir() / subset;
  if (fs::exists(dir)) return "";
  return "needs " + dir.lexically_normal().string() +
         " (the shared data lives beside the checkout, in ../shared/data; or set SVG360_SHARED_DATA)";
}

std::vector<fs::path> SharedSvgs(const std::string& subset) {
  std::vector<fs::path> out;
  const fs::path dir = SharedDataDir() / subset;
  if (!fs::exists(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".svg") out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("svg360-test-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path WriteText(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace svg360::testing
