// Step 0 of inflate.h: hairline cracks between a drawing's regions sealed before the lift.
#include <algorithm>
#include <map>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "svg360/lift/inflate/lift_internal.h"
#include "svg360/util/image.h"

namespace svg360::lift_internal {

namespace {

// Pixels below half opacity with, within `reach` before and after them along their row or their
// column, pixels of two different parts on top (`top`, -1 where none): a gap between two regions,
// not a notch of one region's outline (a scroll's curl) nor a concave corner (solid on one side
// of each line only).
cv::Mat CrackPixels(const cv::Mat& top, int reach) {
  const auto along_rows = [reach](const cv::Mat& t) {
    cv::Mat crack(t.size(), CV_8U, cv::Scalar(0));
    std::vector<int> before(t.cols), after(t.cols);
    for (int y = 0; y < t.rows; ++y) {
      const int* row = t.ptr<int>(y);
      int last = -1;
      for (int x = 0; x < t.cols; ++x) before[x] = last = row[x] >= 0 ? x : last;
      last = -1;
      for (int x = t.cols - 1; x >= 0; --x) after[x] = last = row[x] >= 0 ? x : last;
      for (int x = 0; x < t.cols; ++x)
        if (row[x] < 0 && before[x] >= 0 && after[x] >= 0 && x - before[x] <= reach && after[x] - x <= reach &&
            row[before[x]] != row[after[x]])
          crack.at<uint8_t>(y, x) = 255;
    }
    return crack;
  };
  cv::Mat transposed, across_columns;
  cv::transpose(top, transposed);
  cv::transpose(along_rows(transposed), across_columns);
  return along_rows(top) | across_columns;
}

// The part on top at every pixel where some layer is at least half opaque (-1: none).
cv::Mat TopPartPerPixel(const Drawing& drawing) {
  cv::Mat top(drawing.raster.size(), CV_32S, cv::Scalar(-1));
  for (size_t i = 0; i < drawing.layers.size(); ++i) {
    const Layer& layer = drawing.layers[i];
    for (int y = 0; y < layer.roi.height; ++y)
      for (int x = 0; x < layer.roi.width; ++x)
        if (layer.rgba.at<cv::Vec4b>(y, x)[3] >= 128) top.at<int>(layer.roi.y + y, layer.roi.x + x) = int(i);
  }
  return top;
}

// `layer` given pixels of its own (a drawing's copy shares them with the drawing), grown to hold
// `roi`, its new pixels transparent.
void OwnAndGrowLayer(Layer& layer, const cv::Rect& roi) {
  const cv::Rect grown = layer.roi | roi;
  if (grown == layer.roi) {
    layer.rgba = layer.rgba.clone();
    return;
  }
  cv::Mat rgba(grown.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
  if (layer.roi.area() > 0) layer.rgba.copyTo(rgba(cv::Rect(layer.roi.tl() - grown.tl(), layer.roi.size())));
  layer.rgba = rgba;
  layer.roi = grown;
}

}  // namespace

std::optional<Drawing> SealHairlineCracks(const Drawing& drawing, int max_width_px, int* sealed_pixels) {
  if (sealed_pixels) *sealed_pixels = 0;
  if (max_width_px <= 0 || drawing.raster.empty() || drawing.parts.empty()) return std::nullopt;
  if (std::any_of(drawing.parts.begin(), drawing.parts.end(), [](const Part& p) { return p.fades; })) return std::nullopt;
  const cv::Mat top = TopPartPerPixel(drawing);
  const cv::Mat solid = top >= 0;  // the sources: pixels some part is on top at
  const cv::Mat cracks = CrackPixels(top, max_width_px);
  const int count = cv::countNonZero(cracks);
  if (count == 0) return std::nullopt;

  // Each crack pixel takes the colour and the top part of the nearest solid pixel.
  const cv::Mat nearest = NearestSourcePixel(solid);
  std::map<int, std::vector<std::pair<cv::Point, cv::Point>>> by_part;  // part -> (crack pixel, its source)
  for (int y = 0; y < cracks.rows; ++y)
    for (int x = 0; x < cracks.cols; ++x) {
      if (!cracks.at<uint8_t>(y, x)) continue;
      const cv::Vec2i n = nearest.at<cv::Vec2i>(y, x);
      if (n[0] < 0) continue;
      const cv::Point source(n[0], n[1]);
      by_part[top.at<int>(source)].push_back({{x, y}, source});
    }

  Drawing sealed = drawing;
  sealed.raster = drawing.raster.clone();
  sealed.part_map = drawing.part_map.clone();
  int done = 0;
  for (auto& [part, pixels] : by_part) {
    Layer& layer = sealed.layers[part];
    std::vector<cv::Point> points;
    for (const auto& pair : pixels) points.push_back(pair.first);
    OwnAndGrowLayer(layer, cv::boundingRect(points));
    for (const auto& [p, source] : pixels) {
      cv::Vec4b colour = layer.rgba.at<cv::Vec4b>(source - layer.roi.tl());
      colour[3] = 255;
      layer.rgba.at<cv::Vec4b>(p - layer.roi.tl()) = colour;
      cv::Vec4b& raster = sealed.raster.at<cv::Vec4b>(p);
      raster = sealed.raster.at<cv::Vec4b>(source);
      if (!sealed.part_map.empty()) sealed.part_map.at<uint16_t>(p) = uint16_t(part + 1);
      ++done;
    }
  }
  if (sealed_pixels) *sealed_pixels = done;
  return sealed;
}

}  // namespace svg360::lift_internal
