#include "svg360/eval/roundtrip.h"

#include <map>
#include <opencv2/imgproc.hpp>

#include "svg360/refine/refine.h"
#include "svg360/util/image.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {

double MeanDeltaE(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  std::vector<Rgb> ca, cb;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      const cv::Vec4b p = a.at<cv::Vec4b>(y, x), q = b.at<cv::Vec4b>(y, x);
      ca.push_back({p[0], p[1], p[2]});
      cb.push_back({q[0], q[1], q[2]});
    }
  }
  if (ca.empty()) return 0;
  const auto la = ToLab(ca), lb = ToLab(cb);
  double sum = 0;
  for (size_t i = 0; i < la.size(); ++i) sum += DeltaE2000(la[i], lb[i]);
  return sum / la.size();
}

RoundTrip CompareRoundTrip(const std::string& svg, const ViewRender& source, const std::vector<Part>& parts,
                           int min_part_pixels) {
  InputOptions options;
  options.size = source.rgba.cols;
  options.parts = PartMode::kGroups;
  const Drawing back = BuildDrawing(ParseSvg(svg, "view.svg", options.load), options);
  RoundTrip r;
  r.raster = back.raster;
  r.parts = int(back.parts.size());
  std::map<std::string, int> source_label;
  for (const Part& p : parts) source_label[PartElementId(p.id)] = p.label;
  const cv::Mat solid = AlphaMask(source.rgba);
  double weighted = 0, weight = 0;
  for (const Part& g : back.parts) {
    const auto found = source_label.find(g.id);
    if (found == source_label.end()) continue;
    const cv::Mat want = (source.labels == found->second) & solid, got = back.part_map == g.label;
    const int pixels = cv::countNonZero(want);
    if (pixels < min_part_pixels) continue;
    const double iou = MaskIou(want, got);
    weighted += iou * pixels;
    weight += pixels;
    r.min_part_iou = std::min(r.min_part_iou, iou);
  }
  if (weight > 0) r.weighted_part_iou = weighted / weight;
  r.mean_delta_e = MeanDeltaE(source.rgba, back.raster, solid);
  cv::Mat inner;
  cv::erode(solid, inner, cv::Mat(), {-1, -1}, 1);
  const int inside = cv::countNonZero(inner);
  const int cracks = cv::countNonZero(inner & (AlphaMask(back.raster) == 0));
  r.crack_fraction = inside ? double(cracks) / inside : 0;
  return r;
}

}  // namespace svg360
