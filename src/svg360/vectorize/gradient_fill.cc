#include "svg360/vectorize/gradient_fill.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "svg360/color/color.h"

namespace svg360::vectorize_internal {

namespace {

// At most about this many pixels of a part are read (evenly spaced rows and columns): plenty for
// six affine parameters and a mean colour difference, and cheap next to tracing.
constexpr int64_t kMaxSamples = 1024;
// The most a view may squeeze a part one way against the other (about 83 degrees of turn).
constexpr double kMaxSqueeze = 8.0;

struct Sample {
  cv::Point2d pixel;  // pixel centre in the view
  cv::Point2d input;  // the input-raster point it shows
};

std::vector<Sample> SamplePart(const ViewRender& view, const cv::Mat& visible, const cv::Rect& box) {
  const int64_t count = cv::countNonZero(visible);
  const int step = std::max(1, int(std::ceil(std::sqrt(double(count) / double(kMaxSamples)))));
  std::vector<Sample> samples;
  for (int y = 0; y < box.height; y += step) {
    for (int x = 0; x < box.width; x += step) {
      if (!visible.at<uint8_t>(y, x)) continue;
      const int vx = box.x + x, vy = box.y + y;
      const float depth = view.depth.at<float>(vy, vx);
      if (!std::isfinite(depth)) continue;
      const Eigen::Vector2d p = view.from_input->InputPoint(vx, vy, depth);
      samples.push_back({{vx + 0.5, vy + 0.5}, {p.x(), p.y()}});
    }
  }
  return samples;
}

// Least squares affine map from the samples' view pixels to their input points.
std::optional<Affine2> LeastSquaresViewToInput(const std::vector<Sample>& samples) {
  cv::Matx33d normal = cv::Matx33d::zeros();
  cv::Vec3d right_u(0, 0, 0), right_v(0, 0, 0);
  for (const Sample& s : samples) {
    const cv::Vec3d row(s.pixel.x, s.pixel.y, 1.0);
    normal += row * row.t();
    right_u += row * s.input.x;
    right_v += row * s.input.y;
  }
  cv::Vec3d u, v;
  if (!cv::solve(normal, right_u, u, cv::DECOMP_CHOLESKY) || !cv::solve(normal, right_v, v, cv::DECOMP_CHOLESKY))
    return std::nullopt;
  return Affine2{u[0], v[0], u[1], v[1], u[2], v[2]};
}

// A map's singular values, the larger first.
cv::Vec2d SingularValues(const Affine2& map) {
  cv::Mat w;
  cv::SVD::compute(cv::Mat(cv::Matx22d(map.a, map.c, map.b, map.d)), w, cv::SVD::NO_UV);
  return {w.at<double>(0), w.at<double>(1)};
}

// LeastSquaresViewToInput, refused where degenerate or a sliver.
std::optional<Affine2> FitViewToInput(const std::vector<Sample>& samples) {
  const std::optional<Affine2> map = LeastSquaresViewToInput(samples);
  if (!map || std::abs(map->Determinant()) < 1e-9) return std::nullopt;
  // A part seen nearly edge-on (one direction squeezed over kMaxSqueeze times against the other)
  // is a sliver: no gradient or image to gain there, and the inverse map is extreme.
  const cv::Vec2d w = SingularValues(*map);
  if (w[0] > kMaxSqueeze * w[1]) return std::nullopt;
  return map;
}

Rgb Bytes(const cv::Vec4d& c) {
  auto byte = [](double v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); };
  return {byte(c[0]), byte(c[1]), byte(c[2])};
}

GradientFit MeasureFit(const GradientGeometry& gradient, const Affine2& view_to_input, const std::vector<Sample>& samples,
                       const cv::Mat& rgba) {
  const Affine2 from_raster = gradient.to_raster.Inverse();
  auto color_at = [&](const cv::Point2d& input) {
    const cv::Point2d g = from_raster.Apply(input.x, input.y);
    return gradient.ColorAt(gradient.Parameter(g.x, g.y));
  };
  // Colours first, then one batch conversion to Lab (per-colour conversions cost more than the rest).
  std::vector<Rgb> wanted, drawn, shown_drawn, shown;
  double alpha = 0;
  for (const Sample& s : samples) {
    const cv::Vec4d want = color_at(s.input);
    const cv::Vec4d here = color_at(view_to_input.Apply(s.pixel.x, s.pixel.y));
    wanted.push_back(Bytes(want));
    drawn.push_back(Bytes(here));
    alpha += std::abs(want[3] - here[3]);
    const cv::Vec4b pixel = rgba.at<cv::Vec4b>(int(s.pixel.y), int(s.pixel.x));
    if (pixel[3] < 255 || here[3] < 254.5) continue;
    shown_drawn.push_back(Bytes(here));
    shown.push_back({pixel[0], pixel[1], pixel[2]});
  }
  GradientFit fit;
  fit.samples = static_cast<int>(samples.size());
  fit.mean_delta_e = MeanDeltaE2000(wanted, drawn);
  fit.mean_alpha_error = samples.empty() ? 0 : alpha / double(samples.size());
  fit.mean_delta_e_shown = MeanDeltaE2000(shown_drawn, shown);
  return fit;
}

// Gradient space (or an image's user space) through the input raster to the view's frame units.
Affine2 ToFrame(const PathFrame& frame, const Affine2& view_to_input, const Affine2& to_raster) {
  const Affine2 to_frame{frame.units_per_pixel, 0, 0, frame.units_per_pixel, frame.origin_x, frame.origin_y};
  return to_frame * view_to_input.Inverse() * to_raster;
}

}  // namespace

std::optional<Affine2> ImageInView(const ViewRender& view, const Affine2& image_to_raster, const cv::Mat& visible,
                                   const cv::Rect& box, const PathFrame& frame, double max_residual_px) {
  if (!view.from_input) return std::nullopt;
  const std::vector<Sample> samples = SamplePart(view, visible, box);
  if (samples.size() < 16) return std::nullopt;
  const std::optional<Affine2> view_to_input = FitViewToInput(samples);
  if (!view_to_input) return std::nullopt;
  double residual = 0;
  for (const Sample& s : samples) residual += cv::norm(view_to_input->Apply(s.pixel.x, s.pixel.y) - s.input);
  if (residual / double(samples.size()) > max_residual_px) return std::nullopt;
  return ToFrame(frame, *view_to_input, image_to_raster);
}

std::optional<GradientGeometry> GradientInView(const ViewRender& view, const GradientGeometry& gradient,
                                               const cv::Mat& visible, const cv::Rect& box, const PathFrame& frame,
                                               double max_delta_e, GradientFit* fit) {
  if (!view.from_input) return std::nullopt;
  const std::vector<Sample> samples = SamplePart(view, visible, box);
  if (samples.size() < 16) return std::nullopt;
  const std::optional<Affine2> view_to_input = FitViewToInput(samples);
  if (!view_to_input) return std::nullopt;
  const GradientFit measured = MeasureFit(gradient, *view_to_input, samples, view.rgba);
  if (fit) *fit = measured;
  if (measured.mean_delta_e > max_delta_e || measured.mean_alpha_error > 2 * max_delta_e ||
      measured.mean_delta_e_shown > max_delta_e)
    return std::nullopt;
  GradientGeometry out = gradient;
  out.to_raster = ToFrame(frame, *view_to_input, gradient.to_raster);
  return out;
}

std::optional<GradientGeometry> BillboardGradientInView(const ViewRender& view, const GradientGeometry& gradient,
                                                        const cv::Mat& visible, const cv::Rect& box,
                                                        const cv::Rect& input_box, const PathFrame& frame) {
  if (!view.from_input || input_box.empty()) return std::nullopt;
  const std::vector<Sample> samples = SamplePart(view, visible, box);
  if (samples.size() < 16) return std::nullopt;
  // The view's scale against the input's: the least squeezed direction of the fitted map (a
  // glow turned side-on is squeezed one way only, if at all).
  const std::optional<Affine2> fitted = LeastSquaresViewToInput(samples);
  if (!fitted) return std::nullopt;
  const double scale = SingularValues(*fitted)[0];
  if (!(scale > 1e-6)) return std::nullopt;
  // The part's box centre in the view lands on its box centre in the input.
  const cv::Rect seen = cv::boundingRect(visible) + box.tl();
  const double vx = seen.x + seen.width / 2.0, vy = seen.y + seen.height / 2.0;
  const double ix = input_box.x + input_box.width / 2.0, iy = input_box.y + input_box.height / 2.0;
  const Affine2 view_to_input{scale, 0, 0, scale, ix - scale * vx, iy - scale * vy};
  GradientGeometry out = gradient;
  out.to_raster = ToFrame(frame, view_to_input, gradient.to_raster);
  return out;
}

}  // namespace svg360::vectorize_internal
