// The views' canvas in the input's own terms (issue 17 §1): every view SVG is written in the
// input's user units, so view (0, 0) pasted into the input's document at the origin covers the
// input exactly and every other view is at the same scale.
#pragma once

#include <opencv2/core.hpp>

#include "svg360/lift/asset.h"
#include "svg360/refine/refine.h"
#include "svg360/svg/drawing.h"
#include "svg360/vectorize/trace.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {

// View pixel p in the input's user units: p is input raster pixel
// input_center + (p - center) / k (k = scale / size, as ViewFrameTransform), which is user
// unit view origin + (that - canvas offset) / canvas scale.
PathFrame UserUnitFrame(const CanvasTransform& input, const Asset3D& asset);

// The input root's width and height attributes, grown as the viewBox grew from the input's to
// the views' square of `view_size` pixels in `frame`. A missing or relative (%) attribute stays
// empty (WriteViewSvg then writes the raster's pixels).
SvgSize GrownSvgSize(const Document& doc, const PathFrame& frame, int view_size);

// Where the input's canvas (its viewBox) lands in every view's pixels.
cv::Rect2d InputCanvasInView(const Document& doc, const CanvasTransform& input, const Asset3D& asset);

}  // namespace svg360
