#include <opencv2/imgproc.hpp>

#include "svg360/render/rasterizer.h"
#include "svg360/util/image.h"

namespace svg360 {

cv::Mat ContactSheet(const std::vector<cv::Mat>& rgba_views, const std::vector<std::string>& captions, int thumb,
                     int columns, const std::vector<cv::Mat>* below) {
  const int count = static_cast<int>(rgba_views.size());
  columns = std::max(1, std::min(columns, count));
  const int rows = (count + columns - 1) / columns;
  const int caption_h = 18, images = below ? 2 : 1, cell_h = images * thumb + caption_h;
  cv::Mat sheet(rows * cell_h, columns * thumb, CV_8UC3, cv::Scalar(255, 255, 255));
  auto paste = [&](const cv::Mat& rgba, const cv::Rect& cell) {
    cv::Mat small;
    cv::resize(rgba, small, cv::Size(thumb, thumb), 0, 0, cv::INTER_AREA);
    CompositeOver(small, {255, 255, 255}).copyTo(sheet(cell));
    cv::rectangle(sheet, cell, cv::Scalar(220, 220, 220), 1);
  };
  for (int i = 0; i < count; ++i) {
    const int r = i / columns, c = i % columns;
    const cv::Rect cell(c * thumb, r * cell_h, thumb, thumb);
    paste(rgba_views[i], cell);
    if (below && i < static_cast<int>(below->size())) paste((*below)[i], cell + cv::Point(0, thumb));
    if (i < static_cast<int>(captions.size())) {
      // Small thumbnails (grids past 204 views) show the caption up to its ':' (the view's
      // index): the angles would run into the next cell.
      const std::string text = thumb < 120 ? captions[i].substr(0, captions[i].find(':')) : captions[i];
      cv::putText(sheet, text, {cell.x + 4, cell.y + images * thumb + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                  cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    }
  }
  return sheet;
}

}  // namespace svg360
