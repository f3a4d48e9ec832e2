#include "svg360/util/opencv_extra.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "svg360/util/opencv_extra_table.h"

namespace svg360 {

namespace {

namespace fs = std::filesystem;
constexpr const char* kModuleFile = "libsvg360_opencv_extra.so";


// The folders to look in, in order (see opencv_extra.h).
std::vector<fs::path> ModuleFolders() {
  std::vector<fs::path> folders;
  if (const char* dir = std::getenv("SVG360_MODULE_DIR"); dir && *dir) folders.emplace_back(dir);
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ModuleFolders), &info) && info.dli_fname && *info.dli_fname) {
    std::error_code ec;
    const fs::path binary = fs::canonical(info.dli_fname, ec);
    if (!ec) {
      const fs::path here = binary.parent_path();
      folders.push_back(here / ".." / SVG360_INSTALL_LIBDIR / "svg360");
      folders.push_back(here / "svg360");
      folders.push_back(here / "modules");
    }
  }
  return folders;
}

const OpenCvExtraTable* Load() {
  std::string tried;
  for (const fs::path& folder : ModuleFolders()) {
    const fs::path file = (folder / kModuleFile).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      tried += (tried.empty() ? "" : ", ") + file.string();
      continue;
    }
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      throw std::runtime_error(file.string() + ": cannot load svg360's OpenCV module: " + (why ? why : "dlopen failed"));
    }
    using Entry = const OpenCvExtraTable* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "svg360_opencv_extra_table"));
    const OpenCvExtraTable* table = entry ? entry() : nullptr;
    if (!table || table->version != kOpenCvExtraVersion)
      throw std::runtime_error(file.string() + ": not the OpenCV module this svg360 was built with (version " +
                               std::to_string(table ? table->version : -1) + ", expected " +
                               std::to_string(kOpenCvExtraVersion) + ")");
    return table;  // the module stays loaded for the process's life
  }
  throw std::runtime_error(std::string("cannot find svg360's OpenCV module ") + kModuleFile + " (image files, line " +
                           "thinning, superpixels); looked for " + tried +
                           "; set SVG360_MODULE_DIR to the folder that holds it");
}

const OpenCvExtraTable& Module() {
  static const OpenCvExtraTable* const table = Load();  // once, thread-safe; a failure is retried next call
  return *table;
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, int flags) { return Module().read_image(path, flags); }

cv::Mat ThinZhangSuen(const cv::Mat& mask) {
  cv::Mat skeleton;
  Module().thin_zhang_suen(mask, skeleton);
  return skeleton;
}

cv::Mat GraphSegmentation(const cv::Mat& image, double sigma, float k, int min_size) {
  cv::Mat regions;
  Module().graph_segmentation(image, sigma, k, min_size, regions);
  return regions;
}

cv::Mat SlicoSuperpixels(const cv::Mat& image, int side, int iterations, int min_element_percent, int& count) {
  cv::Mat labels;
  count = Module().slico(image, side, iterations, min_element_percent, labels);
  return labels;
}

}  // namespace svg360
