#include "svg360/lift/inflate/shape.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "svg360/util/error.h"

namespace svg360 {

namespace {
// ChooseObjectShape's thresholds (set on ../shared/data/gt3d, see docs/lift.md).
constexpr double kBoxStraight = 0.4;
}  // namespace

nlohmann::json ShapeCues::ToJson() const {
  return {{"mirror_symmetry", mirror_symmetry},
          {"centred_mirror_symmetry", centred_mirror_symmetry},
          {"symmetric_bands", symmetric_bands},
          {"straight_outline", straight_outline},
          {"dominant_color", dominant_color},
          {"convexity", convexity},
          {"box_fill", box_fill},
          {"quarter_turn_symmetry", quarter_turn_symmetry},
          {"aspect", aspect},
          {"drawn_as_lines", drawn_as_lines}};
}

namespace {

// Counts, over one mask row, the pixels set on both sides of the mirror x -> shift - x (both)
// and on either (either); a set pixel whose image leaves the row counts in `either` alone. The
// images of [lo, hi) are a reversed copy of the row read forwards, so the comparison runs over
// plain arrays (the compiler vectorizes it).
__attribute__((target_clones("avx2", "default"))) void CountMirrored(const uint8_t* __restrict row,
                                                                    const uint8_t* __restrict reversed, int cols,
                                                                    int shift, int64_t& both, int64_t& either) {
  // x and shift - x both in [0, cols): x in [lo, hi).
  const int lo = std::max(0, shift - (cols - 1)), hi = std::min(cols, shift + 1);
  int64_t outside = 0;  // set pixels whose image leaves the row
  for (int x = 0; x < std::min(lo, cols); ++x) outside += row[x] != 0;
  for (int x = std::max(hi, 0); x < cols; ++x) outside += row[x] != 0;
  const int offset = cols - 1 - shift;  // row[shift - x] = reversed[x + offset]
  int32_t both_row = 0, either_row = 0;
  for (int x = lo; x < hi; ++x) {
    const int a = row[x] != 0, m = reversed[x + offset] != 0;
    both_row += a & m;
    either_row += a | m;
  }
  both += both_row;
  either += outside + either_row;
}

}  // namespace

double MirrorIou(const cv::Mat& mask, double axis) {
  // Pixel x (centre x + 0.5) mirrors to 2 axis - x - 0.5 - 0.5 = 2 axis - 1 - x, rounded once
  // per column (-1: outside), not per pixel (the lround calls were most of the shape cues' time).
  std::vector<int> mirrored(size_t(mask.cols));
  for (int x = 0; x < mask.cols; ++x) {
    const long mx = std::lround(2 * axis - 1 - x);
    mirrored[size_t(x)] = mx >= 0 && mx < mask.cols ? int(mx) : -1;
  }
  int64_t both = 0, either = 0;
  // Wherever the rounding makes the mirror x -> shift - x for one integer shift (every axis but
  // those a quarter pixel off the half-pixel grid, where lround's ties split the row), each row
  // is compared with its reversed copy (CountMirrored) instead of gathered through the table
  // per pixel: the shape cues' largest cost, before the views start. The table itself says
  // whether it is such a reversal.
  int shift = 0;
  bool reversal = true;
  for (int x = 0; x < mask.cols; ++x)
    if (mirrored[size_t(x)] >= 0) {
      shift = mirrored[size_t(x)] + x;
      break;
    }
  for (int x = 0; x < mask.cols && reversal; ++x) {
    const int image = shift - x;
    reversal = mirrored[size_t(x)] == (image >= 0 && image < mask.cols ? image : -1);
  }
  if (reversal) {
    std::vector<uint8_t> reversed(size_t(mask.cols));
    for (int y = 0; y < mask.rows; ++y) {
      const uint8_t* row = mask.ptr<uint8_t>(y);
      std::reverse_copy(row, row + mask.cols, reversed.begin());
      CountMirrored(row, reversed.data(), mask.cols, shift, both, either);
    }
    return either ? double(both) / double(either) : 0.0;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      const int mx = mirrored[size_t(x)];
      const bool a = row[x] != 0;
      const bool b = mx >= 0 && row[mx] != 0;
      both += a && b;
      either += a || b;
    }
  }
  return either ? double(both) / double(either) : 0.0;
}

cv::Mat LayerMaskOnRaster(const Layer& layer, cv::Size size) {
  cv::Mat full = cv::Mat::zeros(size, CV_8U);
  if (layer.roi.area() == 0) return full;
  cv::Mat alpha;
  cv::extractChannel(layer.rgba, alpha, 3);
  full(layer.roi).setTo(255, alpha >= 128);
  return full;
}

namespace {

double StraightOutline(const cv::Mat& silhouette) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(silhouette.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const cv::Rect box = cv::boundingRect(silhouette);
  const double diagonal = std::hypot(box.width, box.height);
  const double min_run = diagonal / 10.0, tolerance = std::max(0.75, 0.003 * diagonal);
  double total = 0, straight = 0;
  for (const auto& contour : contours) {
    if (contour.size() < 8) continue;
    total += cv::arcLength(contour, true);
    std::vector<cv::Point> polygon;
    cv::approxPolyDP(contour, polygon, tolerance, true);
    for (size_t i = 0; i < polygon.size(); ++i) {
      const cv::Point a = polygon[i], b = polygon[(i + 1) % polygon.size()];
      const double length = std::hypot(b.x - a.x, b.y - a.y);
      if (length >= min_run) straight += length;
    }
  }
  return total > 0 ? std::min(1.0, straight / total) : 0.0;
}

}  // namespace

namespace {
// The mirror IoU about the best vertical axis within 20 % of the box's width of its centre: a
// crank beside a well or a handle beside a mug moves the box's centre off the object's axis.
// Searched in half-pixel steps on the box's crop, at most 128 px wide (then refined at full
// resolution around the best axis), so it costs a few milliseconds at 512 px.
double BestMirrorIou(const cv::Mat& silhouette, const cv::Rect& box) {
  // The box's rows, widened so that every mirror image about an axis searched lies inside: then
  // the IoU on this region is the IoU on the whole raster.
  const int pad = box.width / 2 + 2;
  const int x0 = std::max(0, box.x - pad), x1 = std::min(silhouette.cols, box.x + box.width + pad);
  const cv::Mat region = silhouette(cv::Rect(x0, box.y, x1 - x0, box.height));
  const double scale = std::min(1.0, 128.0 / std::max(region.cols, region.rows));
  cv::Mat small = region;
  if (scale < 1) {
    cv::resize(region, small, {}, scale, scale, cv::INTER_AREA);
    small = small >= 128;
  }
  const double centre = (box.x + box.width / 2.0 - x0) * scale, reach = 0.2 * box.width * scale;
  double best_axis = centre, best = -1;
  for (double a = centre - reach; a <= centre + reach + 1e-9; a += 0.5) {
    const double iou = MirrorIou(small, a);
    if (iou > best) best = iou, best_axis = a;
  }
  const double axis = best_axis / scale;  // full resolution, refined over +-1 px
  best = 0;
  for (double a = axis - 1 / scale; a <= axis + 1 / scale + 1e-9; a += 0.5) best = std::max(best, MirrorIou(region, a));
  return best;
}

// IoU of a mask (cropped to its bounding box) with its quarter-turned self, both centred on a
// square canvas.
double QuarterTurnIou(const cv::Mat& cropped) {
  const int side = std::max(cropped.cols, cropped.rows);
  cv::Mat square(side, side, CV_8U, cv::Scalar(0));
  cropped.copyTo(square(cv::Rect((side - cropped.cols) / 2, (side - cropped.rows) / 2, cropped.cols, cropped.rows)));
  cv::Mat turned;
  cv::rotate(square, turned, cv::ROTATE_90_CLOCKWISE);
  const double either = cv::countNonZero(square | turned);
  return either > 0 ? cv::countNonZero(square & turned) / either : 0;
}
}  // namespace

namespace {

// Each row's leftmost and rightmost set column of `mask` within `box` (-1 where a row has none).
void RowExtents(const cv::Mat& mask, const cv::Rect& box, std::vector<int>& left, std::vector<int>& right) {
  left.assign(size_t(mask.rows), -1);
  right.assign(size_t(mask.rows), -1);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    int x0 = box.x, x1 = box.x + box.width - 1;
    while (x0 <= x1 && !row[x0]) ++x0;
    if (x0 > x1) continue;
    while (!row[x1]) --x1;
    left[size_t(y)] = x0;
    right[size_t(y)] = x1;
  }
}

// Of the bodies' area, the share in parts mirror symmetric about `axis` (IoU >= 0.8), each
// weighted by how much of the silhouette's width its rows span (a band across the body). Every
// part is measured in its layer's box: its mask is empty outside it.
double SymmetricBands(const Drawing& drawing, const std::vector<int>& decal_root, const cv::Mat& silhouette,
                      const cv::Rect& box, double axis) {
  std::vector<int> row_left, row_right, left, right;
  RowExtents(silhouette, box, row_left, row_right);
  double weight = 0, symmetric = 0;
  for (size_t i = 0; i < drawing.parts.size(); ++i) {
    if (i < decal_root.size() && decal_root[i] != 0) continue;
    const cv::Rect roi = drawing.layers[i].roi & cv::Rect(0, 0, silhouette.cols, silhouette.rows);
    if (roi.empty()) continue;
    const cv::Mat mask = LayerMaskOnRaster(drawing.layers[i], silhouette.size());
    const double area = cv::countNonZero(mask(roi));
    if (area == 0) continue;
    weight += area;
    // The roi's rows at full width: the rows outside add nothing to either count.
    if (MirrorIou(mask.rowRange(roi.y, roi.y + roi.height), axis) < 0.8) continue;
    // A band spans its rows of the silhouette: mean of (its row extent / the silhouette's).
    RowExtents(mask, roi, left, right);
    double spans = 0;
    int rows = 0;
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      if (left[size_t(y)] < 0 || row_left[size_t(y)] < 0) continue;
      spans += double(right[size_t(y)] - left[size_t(y)] + 1) / double(row_right[size_t(y)] - row_left[size_t(y)] + 1);
      ++rows;
    }
    symmetric += area * (rows ? spans / rows : 0);
  }
  return weight > 0 ? symmetric / weight : 0;
}

// The silhouette's area over its convex hulls' (convexity) and over its box's (box fill).
void ConvexityAndBoxFill(const cv::Mat& silhouette, const cv::Rect& box, ShapeCues& cues) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(silhouette.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double hull_area = 0;
  for (const auto& contour : contours) {
    std::vector<cv::Point> hull;
    cv::convexHull(contour, hull);
    hull_area += cv::contourArea(hull);
  }
  const double area = cv::countNonZero(silhouette);
  cues.convexity = hull_area > 0 ? std::min(1.0, area / hull_area) : 0;
  cues.box_fill = area / box.area();
}

// The share of the opaque pixels (alpha >= 128) that show the most common colour. Runs of one
// colour are counted at once (a map update per pixel was a third of the cues' time).
double DominantColor(const cv::Mat& raster) {
  std::map<uint32_t, int64_t> histogram;
  int64_t foreground = 0;
  for (int y = 0; y < raster.rows; ++y) {
    const cv::Vec4b* row = raster.ptr<cv::Vec4b>(y);
    for (int x = 0; x < raster.cols;) {
      if (row[x][3] < 128) {
        ++x;
        continue;
      }
      const uint32_t color = (uint32_t(row[x][0]) << 16) | (uint32_t(row[x][1]) << 8) | row[x][2];
      const int begin = x;
      while (x < raster.cols && row[x][3] >= 128 &&
             ((uint32_t(row[x][0]) << 16) | (uint32_t(row[x][1]) << 8) | row[x][2]) == color)
        ++x;
      foreground += x - begin;
      histogram[color] += x - begin;
    }
  }
  int64_t top = 0;
  for (const auto& [color, count] : histogram) top = std::max(top, count);
  return foreground ? double(top) / double(foreground) : 0;
}

}  // namespace

ShapeCues MeasureShapeCues(const Drawing& drawing, const std::vector<int>& decal_root) {
  ShapeCues cues;
  cv::Mat alpha;
  cv::extractChannel(drawing.raster, alpha, 3);
  const cv::Mat silhouette = alpha >= 128;
  const cv::Rect box = cv::boundingRect(silhouette);
  if (box.area() == 0) return cues;
  const double axis = box.x + box.width / 2.0;
  cues.centred_mirror_symmetry = MirrorIou(silhouette, axis);
  cues.mirror_symmetry = std::max(cues.centred_mirror_symmetry, BestMirrorIou(silhouette, box));
  cues.symmetric_bands = SymmetricBands(drawing, decal_root, silhouette, box, axis);
  cues.straight_outline = StraightOutline(silhouette);
  ConvexityAndBoxFill(silhouette, box, cues);
  cues.aspect = box.height > 0 ? double(box.width) / box.height : 0;
  cues.quarter_turn_symmetry = QuarterTurnIou(silhouette(box));
  cues.dominant_color = DominantColor(drawing.raster);
  cues.drawn_as_lines = drawing.solidified_lines;
  return cues;
}

ShapePrior ChooseShape(const ShapeCues& cues, std::string* reason) {
  char text[200];
  auto decide = [&](ShapePrior shape) {
    if (reason) *reason = text;
    return shape;
  };
  if (cues.straight_outline >= 0.7) {
    std::snprintf(text, sizeof text, "straight outline %.2f >= 0.7", cues.straight_outline);
    return decide(ShapePrior::kExtrude);
  }
  if (cues.mirror_symmetry >= 0.87 && cues.symmetric_bands >= 0.8) {
    std::snprintf(text, sizeof text, "mirror symmetry %.2f >= 0.87 and symmetric bands %.2f >= 0.8",
                  cues.mirror_symmetry, cues.symmetric_bands);
    return decide(ShapePrior::kRevolve);
  }
  if (cues.straight_outline >= 0.4 && cues.mirror_symmetry >= 0.85) {
    std::snprintf(text, sizeof text, "straight outline %.2f >= 0.4 and mirror symmetry %.2f >= 0.85",
                  cues.straight_outline, cues.mirror_symmetry);
    return decide(ShapePrior::kExtrude);
  }
  std::snprintf(text, sizeof text, "symmetry %.2f, bands %.2f, straight outline %.2f: no cue for revolve or extrude",
                cues.mirror_symmetry, cues.symmetric_bands, cues.straight_outline);
  return decide(ShapePrior::kInflate);
}

bool IsLongCompactProfile(const ShapeCues& cues) {
  return cues.centred_mirror_symmetry < kFrontalSymmetry && cues.aspect >= kLongProfileAspect && cues.box_fill >= 0.6 &&
         cues.convexity >= 0.75;
}

bool IsBoxFront(const ShapeCues& cues) {
  return cues.straight_outline >= 0.6 && cues.box_fill >= 0.7 && cues.aspect < kLongProfileAspect;
}

bool IsShortBoxyLineProfile(const ShapeCues& cues) {
  return cues.drawn_as_lines && cues.centred_mirror_symmetry < kFrontalSymmetry && cues.aspect >= 1.1 &&
         cues.aspect < kLongProfileAspect && cues.box_fill >= 0.6 && cues.convexity >= 0.75 && cues.straight_outline >= 0.4;
}

bool IsProfile(const ShapeCues& cues) {
  return IsLongCompactProfile(cues) || IsShortBoxyLineProfile(cues) ||
         (cues.mirror_symmetry < kFrontalSymmetry && !IsBoxFront(cues));
}

ShapePrior ChooseObjectShape(const ShapeCues& cues, std::string* reason) {
  char text[240];
  auto decide = [&](ShapePrior shape) {
    if (reason) *reason = text;
    return shape;
  };
  if (IsLongCompactProfile(cues)) {
    std::snprintf(text, sizeof text,
                  "a profile (centred mirror symmetry %.2f < %.2f), long (aspect %.2f >= %.2f) and compact (box fill "
                  "%.2f, convexity %.2f): a vehicle side-on, a box",
                  cues.centred_mirror_symmetry, kFrontalSymmetry, cues.aspect, kLongProfileAspect, cues.box_fill, cues.convexity);
    return decide(ShapePrior::kExtrude);
  }
  if (IsShortBoxyLineProfile(cues)) {
    std::snprintf(text, sizeof text,
                  "a line icon's profile (centred mirror symmetry %.2f < %.2f), boxy (aspect %.2f, box fill %.2f, "
                  "straight outline %.2f): a box on wheels",
                  cues.centred_mirror_symmetry, kFrontalSymmetry, cues.aspect, cues.box_fill, cues.straight_outline);
    return decide(ShapePrior::kExtrude);
  }
  const bool frontal = !IsProfile(cues);
  // A convex outline that does not fill its box is a rounded solid (a half coconut), unless it
  // is a line icon's polygon: straight runs (>= 0.5) filling most of its box (>= 0.7, as a box
  // front: a house, a store, a monitor; a cone or a lamp fills less and is revolved).
  const bool line_polygon = cues.drawn_as_lines && cues.straight_outline >= 0.5 && cues.box_fill >= 0.7;
  const bool rounded_solid = cues.convexity >= 0.95 && cues.box_fill < 0.85 && !line_polygon;
  if (frontal && cues.mirror_symmetry < kFrontalSymmetry) {
    std::snprintf(text, sizeof text,
                  "a box front (straight outline %.2f >= 0.60, box fill %.2f >= 0.70, aspect %.2f) whose mirror "
                  "symmetry %.2f a detail breaks: a box",
                  cues.straight_outline, cues.box_fill, cues.aspect, cues.mirror_symmetry);
    return decide(ShapePrior::kExtrude);
  }
  const bool straight_front = frontal && cues.straight_outline >= 0.4 && !rounded_solid;
  if (straight_front && !cues.drawn_as_lines && cues.box_fill < kSparseBoxFill) {
    std::snprintf(text, sizeof text,
                  "seen from the front (mirror symmetry %.2f >= %.2f), straight outline %.2f >= 0.40 but sparse (box fill "
                  "%.2f < %.2f): revolved run by run",
                  cues.mirror_symmetry, kFrontalSymmetry, cues.straight_outline, cues.box_fill, kSparseBoxFill);
    return decide(ShapePrior::kRevolve);
  }
  if (straight_front) {
    std::snprintf(text, sizeof text, "seen from the front (mirror symmetry %.2f >= %.2f), straight outline %.2f >= 0.40: a box",
                  cues.mirror_symmetry, kFrontalSymmetry, cues.straight_outline);
    return decide(ShapePrior::kExtrude);
  }
  if (frontal && cues.symmetric_bands >= 0.8 && cues.quarter_turn_symmetry < 0.9) {
    std::snprintf(text, sizeof text, "seen from the front (mirror symmetry %.2f), symmetric bands %.2f >= 0.80: revolved",
                  cues.mirror_symmetry, cues.symmetric_bands);
    return decide(ShapePrior::kRevolve);
  }
  if (frontal && cues.symmetric_bands < 0.8 && !rounded_solid) {
    std::snprintf(text, sizeof text,
                  "seen from the front (mirror symmetry %.2f), curved outline, no bands, not a rounded solid: round "
                  "(each part as deep as it is wide)",
                  cues.mirror_symmetry);
    return decide(ShapePrior::kRound);
  }
  if (frontal) {
    std::snprintf(text, sizeof text,
                  "seen from the front (mirror symmetry %.2f), %s: inflated",
                  cues.mirror_symmetry,
                  cues.symmetric_bands >= 0.8 ? "symmetric bands but a quarter turn leaves it as it is (a disc seen face on)"
                                              : "convex and not filling its box (a rounded solid)");
    return decide(ShapePrior::kInflate);
  }
  std::snprintf(text, sizeof text, "a profile (mirror symmetry %.2f < %.2f): round (a torso as deep as it is tall)",
                cues.mirror_symmetry, kFrontalSymmetry);
  return decide(ShapePrior::kRound);
}

}  // namespace svg360
