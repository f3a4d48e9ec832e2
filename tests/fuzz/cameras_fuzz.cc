// libFuzzer target: a views folder's cameras.json (`--lifter views:DIR`). Any bytes either read
// into views whose first is the input view (0, 0), all of one square size with RGBA, labels and
// depth of that size, pitches within -90..90 and a positive frame scale when one is given, or
// are refused with InputError. The folder holds small PNGs the JSON can name: `v.png` and
// `w.png` (4x4 RGBA), `d.png` (4x4 16-bit depth), `rgb.png` (no alpha), `big.png` (8x8 RGBA).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "svg360/import/import.h"
#include "fuzz_folder.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = svg360::fuzz::QuietFolder("cameras");
    cv::Mat rgba(4, 4, CV_8UC4, cv::Scalar(40, 80, 160, 255));
    rgba.at<cv::Vec4b>(0, 0)[3] = 0;
    cv::imwrite((d / "v.png").string(), rgba);
    cv::imwrite((d / "w.png").string(), rgba);
    cv::imwrite((d / "big.png").string(), cv::Mat(8, 8, CV_8UC4, cv::Scalar(1, 2, 3, 255)));
    cv::imwrite((d / "rgb.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
    cv::Mat depth(4, 4, CV_16U, cv::Scalar(1000));
    depth.at<uint16_t>(0, 0) = 0;
    cv::imwrite((d / "d.png").string(), depth);
    return d;
  }();
  std::ofstream(dir / "cameras.json", std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    const svg360::ImportedViews v = svg360::ReadViewsFolder(dir);
    if (v.views.empty() || v.views.size() != v.renders.size() || v.size <= 0) __builtin_trap();
    if (v.views[0].yaw != 0 || v.views[0].pitch != 0) __builtin_trap();
    for (size_t i = 0; i < v.views.size(); ++i) {
      if (!(v.views[i].pitch >= -90 && v.views[i].pitch <= 90) || !std::isfinite(v.views[i].yaw)) __builtin_trap();
      const svg360::ViewRender& r = v.renders[i];
      if (r.rgba.type() != CV_8UC4 || r.rgba.rows != v.size || r.rgba.cols != v.size) __builtin_trap();
      if (r.labels.size() != r.rgba.size() || r.depth.size() != r.rgba.size()) __builtin_trap();
    }
    if (v.has_frame && !(v.scale > 0 && std::isfinite(v.scale) && v.center.allFinite())) __builtin_trap();
  } catch (const svg360::InputError&) {
  }
  return 0;
}
