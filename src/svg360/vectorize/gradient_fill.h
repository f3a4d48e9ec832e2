// A part filled with a gradient, drawn in a view as one SVG gradient instead of flat bands, and
// an embedded image drawn as the image (issue 40): the view shows the input raster carried on the lift's surfaces, so where the map
// from the view's pixels to the input raster is close to affine over the part, the input's
// gradient composed with that map is the part's gradient in the view. Internal to vectorize/.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "svg360/render/view_render.h"
#include "svg360/svg/gradient.h"
#include "svg360/vectorize/trace.h"

namespace svg360::vectorize_internal {

// How well the fitted map draws the part's gradient: mean CIEDE2000 and mean alpha difference
// (of 255) between the gradient at each sampled pixel's own input point and at the fitted one;
// and the mean CIEDE2000 between the drawn gradient and what the view shows there, over its
// opaque pixels (an overlay the part map gave to this part, a blurred glow over it, shading).
struct GradientFit {
  double mean_delta_e = 0;
  double mean_alpha_error = 0;
  double mean_delta_e_shown = 0;
  int samples = 0;
};

// The input's `gradient` (its to_raster: gradient space to input-raster pixels) as seen in
// `view` over the part's pixels `visible` (CV_8U over `box`), with to_raster remapped to the
// view's `frame` units; nullopt when the view has no InputProjection, the part shows fewer than
// 16 pixels, the fit is off by more than `max_delta_e` (or 2 x that in alpha), or the drawn
// gradient is more than `max_delta_e` from what the view shows. `fit` receives the figures.
std::optional<GradientGeometry> GradientInView(const ViewRender& view, const GradientGeometry& gradient,
                                               const cv::Mat& visible, const cv::Rect& box, const PathFrame& frame,
                                               double max_delta_e, GradientFit* fit = nullptr);

// A glow's gradient (a part that fades) in a view where its surface does not carry it affinely:
// drawn as in the input, unsqueezed, its input box's centre (`input_box`, input raster pixels)
// on the centre of the part's box in the view, at the view's scale (the least squeezed
// direction of the map fitted from the view's pixels to the input). A volume of light looks the
// same from every side. nullopt without an InputProjection or with fewer than 16 pixels.
std::optional<GradientGeometry> BillboardGradientInView(const ViewRender& view, const GradientGeometry& gradient,
                                                        const cv::Mat& visible, const cv::Rect& box,
                                                        const cv::Rect& input_box, const PathFrame& frame);

// An embedded image seen in `view`: the map from the image element's user space to the view's
// `frame` units, through the affine map from the view's pixels to the input raster fitted over
// the part's pixels (`visible` over `box`); nullopt without an InputProjection, with fewer than
// 16 pixels, or where the pixels' own input points lie farther than `max_residual_px` (mean,
// input pixels) from the fitted map.
std::optional<Affine2> ImageInView(const ViewRender& view, const Affine2& image_to_raster, const cv::Mat& visible,
                                   const cv::Rect& box, const PathFrame& frame, double max_residual_px);

}  // namespace svg360::vectorize_internal
