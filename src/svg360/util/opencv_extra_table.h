// The table of functions libsvg360_opencv_extra.so exports (see opencv_extra.h): shared by the
// module and its loader, so both agree on it. Bump kOpenCvExtraVersion when it changes.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace svg360 {

inline constexpr int kOpenCvExtraVersion = 1;

struct OpenCvExtraTable {
  int version = kOpenCvExtraVersion;
  // cv::imread(path, flags).
  cv::Mat (*read_image)(const std::string& path, int flags) = nullptr;
  // cv::ximgproc::thinning(mask, skeleton, THINNING_ZHANGSUEN).
  void (*thin_zhang_suen)(const cv::Mat& mask, cv::Mat& skeleton) = nullptr;
  // cv::ximgproc::segmentation::createGraphSegmentation(sigma, k, min_size)->processImage.
  void (*graph_segmentation)(const cv::Mat& image, double sigma, float k, int min_size, cv::Mat& regions) = nullptr;
  // cv::ximgproc::createSuperpixelSLIC(image, SLICO, side): iterate, enforceLabelConnectivity,
  // getLabels; returns getNumberOfSuperpixels.
  int (*slico)(const cv::Mat& image, int side, int iterations, int min_element_percent, cv::Mat& labels) = nullptr;
};

}  // namespace svg360

// The module's one exported symbol.
extern "C" const svg360::OpenCvExtraTable* svg360_opencv_extra_table();
