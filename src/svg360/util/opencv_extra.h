// OpenCV's image codecs and contrib image processing, loaded on first use.
//
// imgcodecs and ximgproc pull in about 110 shared libraries (GDAL, DICOM, OpenEXR, codecs, ...):
// loading and relocating them was most of a command's start-up, and `svg360 batch` starts one
// command per file. Most commands never read an image file, thin a line or segment a
// render, so these calls live in a module (libsvg360_opencv_extra.so) that is dlopen()ed the
// first time one of them is called. It is looked for in $SVG360_MODULE_DIR, then beside the
// binary that holds this code: ../<libdir>/svg360 (an installed program), svg360/ (an installed
// libsvg360.so) and modules/ (the build tree). When it cannot be loaded, the call throws
// std::runtime_error naming the folders it tried.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // the cv::IMREAD_* flags only: nothing of it is linked
#include <string>

namespace svg360 {

// cv::imread(path, flags); an empty image when OpenCV cannot read the file.
cv::Mat ReadImageFile(const std::string& path, int flags);

// The one-pixel-wide skeleton of a CV_8U mask (Zhang-Suen thinning, cv::ximgproc::thinning).
cv::Mat ThinZhangSuen(const cv::Mat& mask);

// Felzenszwalb-Huttenlocher graph segmentation of an image (cv::ximgproc GraphSegmentation):
// CV_32S region ids.
cv::Mat GraphSegmentation(const cv::Mat& image, double sigma, float k, int min_size);

// SLICO superpixels of `image` with a nominal side of `side` pixels after `iterations`, pieces
// under `min_element_percent` % of a superpixel merged (cv::ximgproc SuperpixelSLIC): CV_32S
// labels; `count` receives the number of superpixels.
cv::Mat SlicoSuperpixels(const cv::Mat& image, int side, int iterations, int min_element_percent, int& count);

}  // namespace svg360
