// Where a drawing's user units land on a raster: the one mapping the input stage renders with, and
// the views' frame reuses (lift/asset.h). Plain numbers, so the stages after svg/ need not see
// the document or librsvg.
#pragma once

namespace svg360 {

// Canvas mapping: pixel = offset + scale * (user - view origin).
struct CanvasTransform {
  int size = 0;          // square raster side in pixels
  double scale = 1;      // pixels per user unit
  double offset_x = 0, offset_y = 0;  // where the viewBox's top-left corner lands, in pixels
  double view_x = 0, view_y = 0;
};

}  // namespace svg360
