// libsvg360_opencv_extra.so: OpenCV's image codecs and its contrib image processing (imgcodecs,
// ximgproc) behind one table of functions, loaded by opencv_extra.cc on first use. It links
// nothing of svg360.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/ximgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>
#include <opencv2/ximgproc/slic.hpp>

#include "svg360/util/opencv_extra_table.h"

namespace {

cv::Mat ReadImage(const std::string& path, int flags) { return cv::imread(path, flags); }

void ThinZhangSuen(const cv::Mat& mask, cv::Mat& skeleton) {
  cv::ximgproc::thinning(mask, skeleton, cv::ximgproc::THINNING_ZHANGSUEN);
}

void GraphSegmentation(const cv::Mat& image, double sigma, float k, int min_size, cv::Mat& regions) {
  cv::ximgproc::segmentation::createGraphSegmentation(sigma, k, min_size)->processImage(image, regions);
}

int Slico(const cv::Mat& image, int side, int iterations, int min_element_percent, cv::Mat& labels) {
  auto slic = cv::ximgproc::createSuperpixelSLIC(image, cv::ximgproc::SLICO, side);
  slic->iterate(iterations);
  slic->enforceLabelConnectivity(min_element_percent);
  slic->getLabels(labels);
  return slic->getNumberOfSuperpixels();
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const svg360::OpenCvExtraTable* svg360_opencv_extra_table() {
  static const svg360::OpenCvExtraTable table{svg360::kOpenCvExtraVersion, ReadImage, ThinZhangSuen, GraphSegmentation,
                                              Slico};
  return &table;
}
