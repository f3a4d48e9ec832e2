#include <opencv2/imgproc.hpp>

#include "svg360/render/rasterizer.h"
#include "svg360/util/image.h"

namespace svg360 {

cv::Mat ContactSheet(const std::vector<cv::Mat>& rgba_views, const std::vector<std::string>& captions, int thumb,
                     int columns) {
  const int count = static_cast<int>(rgba_views.size());
  columns = std::max(1, std::min(columns, count));
  const int rows = (count + columns - 1) / columns;
  const int caption_h = 18;
  cv::Mat sheet(rows * (thumb + caption_h), columns * thumb, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < count; ++i) {
    const int r = i / columns, c = i % columns;
    cv::Mat small;
    cv::resize(rgba_views[i], small, cv::Size(thumb, thumb), 0, 0, cv::INTER_AREA);
    const cv::Mat rgb = CompositeOver(small, {255, 255, 255});
    const cv::Rect cell(c * thumb, r * (thumb + caption_h), thumb, thumb);
    rgb.copyTo(sheet(cell));
    cv::rectangle(sheet, cell, cv::Scalar(220, 220, 220), 1);
    if (i < static_cast<int>(captions.size())) {
      cv::putText(sheet, captions[i], {cell.x + 4, cell.y + thumb + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                  cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace svg360
