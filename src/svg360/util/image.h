// Image conventions used everywhere in svg360:
//  * colour images are cv::Mat CV_8UC4 in R,G,B,A channel order with straight (un-premultiplied)
//    alpha; (0,0) is the top-left pixel, x to the right, y down;
//  * label images (part maps) are CV_16UC1, 0 = background;
//  * depth maps are CV_32FC1 in object units, +inf where nothing was hit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace svg360 {

// Writes an image as PNG: 8-bit RGBA (R first), RGB (R first) or gray, or 16-bit gray (part
// ids, depth). Throws std::runtime_error naming the path.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

// Reads a PNG as RGBA (R first); throws InputError naming the file when it cannot be read.
cv::Mat ReadPngRgba(const std::filesystem::path& path);

// Encodes an image WritePng takes as PNG bytes (deterministic: same pixels, same bytes).
std::vector<uint8_t> EncodePng(const cv::Mat& image);

// False-colour rendering of a label image: label 0 is white, every other label a fixed colour
// derived from its value (stable across runs and views).
cv::Mat ColorizeLabels(const cv::Mat& labels);

// The colour used for `label` by ColorizeLabels, as R,G,B.
cv::Vec3b LabelColor(int label);

// Composites a straight-alpha RGBA image over an opaque background colour; returns RGB (R first).
cv::Mat CompositeOver(const cv::Mat& rgba, cv::Vec3b background);

// Intersection over union of two binary masks (non-zero = inside). 1 when both are empty.
double MaskIou(const cv::Mat& a, const cv::Mat& b);

// Share of both masks' pixels within `r` px of the other mask: 1 when every pixel of each has
// the other within r px (1 when both are empty). Unlike IoU it does not grow worse as a shape
// grows thinner for the same boundary error: a thin part moved or dilated by a pixel still
// agrees within 1 px, a part that pops in or out does not.
double MaskAgreementWithin(const cv::Mat& a, const cv::Mat& b, int r);

// `image` (8-bit, any channel count) shrunk to `size` by area averaging: each output pixel the
// mean of the source area it covers, partial pixels weighted by their overlap (what
// cv::resize's INTER_AREA computes, within one level of rounding). Separable, in fixed point:
// several times faster than INTER_AREA at the thumbnails' non-integer ratios. Sizes larger than
// the image's are refused.
cv::Mat ShrinkByArea(const cv::Mat& image, cv::Size size);

// Alpha >= threshold (0..255) as a CV_8U 0/255 mask.
cv::Mat AlphaMask(const cv::Mat& rgba, int threshold = 128);

// For every pixel, the nearest nonzero pixel of the CV_8U mask `sources` (itself where nonzero;
// L2 distance, cv::distanceTransform's 5x5 mask): CV_32SC2 (x, y), or (-1, -1) where `sources`
// is all zero.
cv::Mat NearestSourcePixel(const cv::Mat& sources);

// Mean SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 0.01, K2 0.03) of the
// luminance of two RGBA images composited over white.
double Ssim(const cv::Mat& rgba_a, const cv::Mat& rgba_b);

}  // namespace svg360
