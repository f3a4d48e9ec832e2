// The view side of the line path: one rendered view (part ids and depth) as a line icon.
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/lines/centre_lines.h"
#include "svg360/lines/input_strokes.h"
#include "svg360/lines/lines.h"
#include "svg360/segment/segment.h"
#include "svg360/util/opencv_extra.h"
#include "svg360/vectorize/trace.h"

namespace svg360 {

namespace {

using lines_internal::CentreLines;
using lines_internal::InputStrokeView;
using lines_internal::Polyline;
using lines_internal::TracedLine;

// A stroke part wider than this many stroke widths in a view is drawn by its outline.
constexpr double kWideStroke = 1.6;

const LinePart& RoleOf(const std::vector<LinePart>& parts, int label) {
  static const LinePart kDiscovered;  // a part propagation found: drawn as a body
  return label >= 1 && label <= static_cast<int>(parts.size()) ? parts[label - 1] : kDiscovered;
}

// The view's labels with every stroke part replaced by what lies under it: a decal by its host
// body, a free tube by the nearest pixel that is not a tube (a body or the background), so
// bodies' outlines run on under the lines drawn over them.
cv::Mat BodyLabels(const cv::Mat& labels, const std::vector<LinePart>& parts) {
  cv::Mat body = labels.clone();
  constexpr uint16_t kBackground = 65535;  // background stand-in while filling from the nearest
  cv::Mat free_mask(labels.size(), CV_8U, cv::Scalar(0));
  bool any_free = false;
  for (int y = 0; y < labels.rows; ++y) {
    uint16_t* b = body.ptr<uint16_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const LinePart& part = RoleOf(parts, b[x]);
      if (b[x] == 0) {
        b[x] = kBackground;
      } else if (part.role == LineRole::kDecal && part.host > 0) {
        b[x] = static_cast<uint16_t>(part.host);
      } else if (part.role != LineRole::kBody) {
        b[x] = 0;
        free_mask.at<uint8_t>(y, x) = 255;
        any_free = true;
      }
    }
  }
  if (any_free) FillFromNearest(body, free_mask);
  body.setTo(0, body == kBackground);
  return body;
}

// The parts' roles in one view: a stroke part seen much wider than its stroke (a tube seen end
// on, a line revolved into a disc) is drawn as a body, by its outline: its skeleton would be a
// tangle of spurs.
std::vector<LinePart> ViewRoles(const cv::Mat& labels, const std::vector<LinePart>& parts, double px_per_unit) {
  std::vector<LinePart> roles = parts;
  for (size_t i = 0; i < roles.size(); ++i) {
    if (roles[i].role == LineRole::kBody || roles[i].role == LineRole::kFill) continue;
    const cv::Mat mask = labels == static_cast<int>(i + 1);
    const cv::Rect box = (cv::boundingRect(mask) - cv::Point(1, 1) + cv::Size(2, 2)) & cv::Rect(0, 0, mask.cols, mask.rows);
    if (box.area() == 0) continue;
    cv::Mat inside;
    cv::distanceTransform(mask(box), inside, cv::DIST_L2, cv::DIST_MASK_5);
    double widest = 0;
    cv::minMaxLoc(inside, nullptr, &widest);
    if (2 * widest > kWideStroke * roles[i].stroke.width * px_per_unit) roles[i].role = LineRole::kBody;
  }
  return roles;
}

// Back-to-front rank of every body in the view (PartOrder on the body labels).
std::map<int, int> FrontRank(const cv::Mat& body, const ViewRender& view) {
  ViewRender bodies;
  bodies.labels = body;
  bodies.depth = view.depth;
  bodies.rgba = view.rgba;
  std::map<int, int> rank;
  const std::vector<int> order = PartOrder(bodies);
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);
  return rank;
}

// Splits a closed chain of boundary pixels into the runs where `keep` holds. A chain kept
// whole stays closed.
std::vector<TracedLine> KeptRuns(const std::vector<cv::Point>& chain, const std::vector<bool>& keep) {
  std::vector<TracedLine> runs;
  const size_t n = chain.size();
  auto centre = [](cv::Point p) { return cv::Point2f(p.x + 0.5f, p.y + 0.5f); };
  const size_t first_dropped = std::find(keep.begin(), keep.end(), false) - keep.begin();
  if (first_dropped == n) {
    TracedLine line;
    for (const cv::Point& p : chain) line.points.push_back(centre(p));
    line.closed = true;
    runs.push_back(std::move(line));
    return runs;
  }
  TracedLine current;
  for (size_t k = 1; k <= n; ++k) {  // start just after a dropped point so no run wraps
    const size_t i = (first_dropped + k) % n;
    if (keep[i]) {
      current.points.push_back(centre(chain[i]));
    } else if (!current.points.empty()) {
      runs.push_back(std::move(current));
      current = {};
    }
  }
  if (!current.points.empty()) runs.push_back(std::move(current));
  return runs;
}

// The outline a body draws: its boundary pixels where the pixel across is the background or a
// body behind it (the body in front owns a shared outline, so it is drawn once).
// Runs shorter than `min_run_px` (a pixel or two where a neighbour's outline grazes) are left out.
std::vector<TracedLine> BodyOutline(const cv::Mat& body, int label, const std::map<int, int>& rank, double min_run_px) {
  const cv::Mat mask = body == label;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const int own_rank = rank.count(label) ? rank.at(label) : 0;
  const cv::Rect frame(0, 0, body.cols, body.rows);
  std::vector<TracedLine> lines;
  for (const auto& chain : contours) {
    std::vector<bool> keep(chain.size(), false);
    for (size_t i = 0; i < chain.size(); ++i) {
      for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
        const cv::Point q = chain[i] + d;
        const int other = frame.contains(q) ? body.at<uint16_t>(q) : 0;
        if (other == label) continue;
        const int other_rank = rank.count(other) ? rank.at(other) : -1;
        if (other == 0 || other_rank < own_rank || (other_rank == own_rank && other < label)) keep[i] = true;
      }
    }
    for (TracedLine& run : KeptRuns(chain, keep))
      if (run.closed || cv::arcLength(run.points, false) >= min_run_px) lines.push_back(std::move(run));
  }
  return lines;
}

// ---- creases: where the lifted surface folds ----

// Per pixel, the surface normal from the depth (in pixels: orthographic views), by central
// differences within one body; (0, 0, 0) where a neighbour lies on another body or nothing.
cv::Mat DepthNormals(const cv::Mat& body, const cv::Mat& depth, double pixels_per_unit) {
  cv::Mat normals(body.size(), CV_32FC3, cv::Scalar(0, 0, 0));
  for (int y = 1; y + 1 < body.rows; ++y) {
    for (int x = 1; x + 1 < body.cols; ++x) {
      const uint16_t k = body.at<uint16_t>(y, x);
      if (!k || body.at<uint16_t>(y, x - 1) != k || body.at<uint16_t>(y, x + 1) != k || body.at<uint16_t>(y - 1, x) != k ||
          body.at<uint16_t>(y + 1, x) != k)
        continue;
      const float l = depth.at<float>(y, x - 1), r = depth.at<float>(y, x + 1);
      const float u = depth.at<float>(y - 1, x), d = depth.at<float>(y + 1, x);
      if (!std::isfinite(l) || !std::isfinite(r) || !std::isfinite(u) || !std::isfinite(d)) continue;
      const float gx = 0.5f * (r - l) * float(pixels_per_unit), gy = 0.5f * (d - u) * float(pixels_per_unit);
      const float norm = std::sqrt(gx * gx + gy * gy + 1.f);
      normals.at<cv::Vec3f>(y, x) = cv::Vec3f(-gx / norm, -gy / norm, 1.f / norm);
    }
  }
  return normals;
}

// The creases of every body: pixels where the normals `step` pixels to either side (across,
// along or diagonally) turn by more than `degrees`, at least `clearance_px` inside the body's
// outline (nearer, the outline's stroke covers them). An occluding fold of a body over itself
// (a near leg over the far one) turns its normals as sharply and is found the same way.
cv::Mat CreaseMask(const cv::Mat& body, const cv::Mat& depth, double pixels_per_unit, double degrees, double clearance_px) {
  cv::Mat crease(body.size(), CV_8U, cv::Scalar(0));
  if (degrees <= 0 || depth.empty()) return crease;
  const cv::Mat normals = DepthNormals(body, depth, pixels_per_unit);
  // Distance to the nearest pixel of another body (or the background).
  cv::Mat edge(body.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < body.rows; ++y)
    for (int x = 0; x < body.cols; ++x) {
      const uint16_t k = body.at<uint16_t>(y, x);
      const bool border = !k || (x + 1 < body.cols && body.at<uint16_t>(y, x + 1) != k) ||
                          (y + 1 < body.rows && body.at<uint16_t>(y + 1, x) != k) ||
                          (x > 0 && body.at<uint16_t>(y, x - 1) != k) || (y > 0 && body.at<uint16_t>(y - 1, x) != k);
      if (border) edge.at<uint8_t>(y, x) = 0;
    }
  cv::Mat clearance;
  cv::distanceTransform(edge, clearance, cv::DIST_L2, cv::DIST_MASK_5);
  const float min_cos = static_cast<float>(std::cos(degrees * CV_PI / 180.0));
  constexpr int kStep = 3;
  const cv::Point steps[] = {{kStep, 0}, {0, kStep}, {kStep, kStep}, {kStep, -kStep}};
  const cv::Rect frame(0, 0, body.cols, body.rows);
  for (int y = 0; y < body.rows; ++y) {
    for (int x = 0; x < body.cols; ++x) {
      if (clearance.at<float>(y, x) < clearance_px) continue;
      for (const cv::Point& e : steps) {
        const cv::Point a(x - e.x, y - e.y), b(x + e.x, y + e.y);
        if (!frame.contains(a) || !frame.contains(b)) continue;
        const cv::Vec3f& na = normals.at<cv::Vec3f>(a);
        const cv::Vec3f& nb = normals.at<cv::Vec3f>(b);
        if (na[2] == 0 || nb[2] == 0) continue;
        if (na.dot(nb) < min_cos) {
          crease.at<uint8_t>(y, x) = 255;
          break;
        }
      }
    }
  }
  return crease;
}

// The centre lines of the crease pixels on body `label`, in view pixels.
std::vector<TracedLine> BodyCreases(const cv::Mat& crease, const cv::Mat& body, int label, double min_branch_px) {
  const cv::Mat mask = crease & (body == label);
  const cv::Rect box = (cv::boundingRect(mask) - cv::Point(1, 1) + cv::Size(2, 2)) & cv::Rect(0, 0, mask.cols, mask.rows);
  if (box.area() == 0 || cv::countNonZero(mask(box)) == 0) return {};
  std::vector<TracedLine> lines = CentreLines(mask(box).clone(), 0.3 * min_branch_px, min_branch_px);
  for (TracedLine& line : lines)
    for (cv::Point2f& p : line.points) p += cv::Point2f(float(box.x), float(box.y));
  // A crease shorter than the stroke is wide is a bump, not a fold.
  lines.erase(std::remove_if(lines.begin(), lines.end(),
                             [&](const TracedLine& l) { return l.points.size() < 2 || cv::arcLength(l.points, false) < min_branch_px; }),
              lines.end());
  return lines;
}

// ---- writing ----

// A Gaussian of `sigma_px` along `p`; open ends stay put (the window shrinks towards them).
Polyline GaussianAlong(const Polyline& p, bool closed, double sigma_px) {
  const int n = static_cast<int>(p.size());
  if (n < 3 || sigma_px <= 0) return p;
  const int radius = std::min(n / 2, static_cast<int>(std::ceil(2.5 * sigma_px)));
  std::vector<float> weights(2 * radius + 1);
  for (int k = -radius; k <= radius; ++k) weights[k + radius] = std::exp(-0.5f * k * k / float(sigma_px * sigma_px));
  Polyline smooth(n);
  for (int i = 0; i < n; ++i) {
    const int r = closed ? radius : std::min({radius, i, n - 1 - i});
    cv::Point2f sum(0, 0);
    float total = 0;
    for (int k = -r; k <= r; ++k) {
      sum += weights[k + radius] * p[((i + k) % n + n) % n];
      total += weights[k + radius];
    }
    smooth[i] = sum / total;
  }
  return smooth;
}

// Smooths the pixel staircase and the mesh's facets (GaussianAlong, each run between corners on
// its own, so a sharp turn stays sharp) and simplifies (Douglas-Peucker within `tolerance_px`).
Polyline SmoothAndSimplify(const TracedLine& line, double sigma_px, double tolerance_px) {
  Polyline smooth;
  if (line.corners.empty()) {
    smooth = GaussianAlong(line.points, line.closed, sigma_px);
  } else {
    std::vector<size_t> cuts = {0};
    for (size_t c : line.corners)
      if (c > cuts.back() && c + 1 < line.points.size()) cuts.push_back(c);
    cuts.push_back(line.points.size() - 1);
    smooth.push_back(line.points.front());
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
      const Polyline run(line.points.begin() + cuts[k], line.points.begin() + cuts[k + 1] + 1);
      const Polyline s = GaussianAlong(run, false, sigma_px);
      smooth.insert(smooth.end(), s.begin() + 1, s.end());
    }
  }
  if (tolerance_px <= 0 || smooth.size() < 3) return smooth;
  Polyline simple;
  cv::approxPolyDP(smooth, simple, tolerance_px, line.closed);
  return simple;
}

// The unit tangent at vertex i of a polyline through its neighbours, or (0, 0) at a corner
// (the line turns by more than `corner_degrees` there) and at an open line's ends.
cv::Point2f VertexTangent(const Polyline& p, bool closed, size_t i, double corner_degrees) {
  const size_t n = p.size();
  if (!closed && (i == 0 || i + 1 == n)) return {0, 0};
  const cv::Point2f in = p[i] - p[(i + n - 1) % n], out = p[(i + 1) % n] - p[i];
  const float lin = std::hypot(in.x, in.y), lout = std::hypot(out.x, out.y);
  if (lin <= 0 || lout <= 0) return {0, 0};
  if (in.dot(out) / (lin * lout) < std::cos(corner_degrees * CV_PI / 180.0)) return {0, 0};
  const cv::Point2f t = in / lin + out / lout;
  const float lt = std::hypot(t.x, t.y);
  return lt > 0 ? t / lt : cv::Point2f(0, 0);
}

// SVG path data through the simplified vertices: a smooth cubic Bézier through every vertex
// (tangents from its neighbours, handles at most a third of the segments beside them, so
// nothing overshoots), sharp at corners; one pixel long for a dot (round caps draw it).
std::string PathData(const Polyline& points, bool closed, const PathFrame& frame, int decimals) {
  constexpr double kCornerDegrees = 50;
  auto x = [&](float v) { return FormatNumber(frame.origin_x + frame.units_per_pixel * v, decimals); };
  auto y = [&](float v) { return FormatNumber(frame.origin_y + frame.units_per_pixel * v, decimals); };
  auto xy = [&](cv::Point2f p) { return x(p.x) + " " + y(p.y); };
  std::string d = "M" + xy(points[0]);
  if (points.size() == 1) return d + "h" + FormatNumber(frame.units_per_pixel, decimals);
  const size_t n = points.size(), segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const cv::Point2f a = points[i], b = points[(i + 1) % n];
    const cv::Point2f ta = VertexTangent(points, closed, i, kCornerDegrees);
    const cv::Point2f tb = VertexTangent(points, closed, (i + 1) % n, kCornerDegrees);
    if (ta == cv::Point2f(0, 0) && tb == cv::Point2f(0, 0)) {
      d += "L" + xy(b);
      continue;
    }
    // Each handle a third of the shorter of the two segments at its vertex: a long straight
    // edge beside a tight turn stays straight instead of bowing out.
    auto length = [&](size_t j) {  // of segment j -> j + 1 (0 past an open line's ends)
      if (!closed && j + 1 >= n) return 0.f;
      const cv::Point2f e = points[(j + 1) % n] - points[j % n];
      return std::hypot(e.x, e.y);
    };
    const float here = length(i);
    const float before = closed || i > 0 ? length((i + n - 1) % n) : here;
    const float after = closed || i + 2 < n ? length((i + 1) % n) : here;
    const float ha = std::min(here, before) / 3.f, hb = std::min(here, after) / 3.f;
    d += "C" + xy(a + ta * ha) + " " + xy(b - tb * hb) + " " + xy(b);
  }
  if (closed) d += "Z";
  return d;
}

}  // namespace

std::vector<std::vector<cv::Point2f>> StrokeCentreLines(const cv::Mat& mask, double min_branch_px, double width_px) {
  std::vector<std::vector<cv::Point2f>> out;
  for (TracedLine& line : CentreLines(mask, min_branch_px, width_px)) out.push_back(std::move(line.points));
  return out;
}

namespace {

// A filled element of a mixed drawing (LineRole::kFill): its shape in the view traced as one
// filled layer of its own colour, at the renderer's sample resolution where it kept it.
PartVector FilledPart(const ViewRender& view, int label, const LinePart& part, const PathFrame& frame) {
  PartVector out;
  out.label = label;
  out.opacity = part.fill_opacity;
  const bool hires = !view.sample_labels.empty() && view.supersample > 1;
  const cv::Mat mask = hires ? view.sample_labels == label : view.labels == label;
  if (cv::countNonZero(mask) == 0) return out;
  ColorLayer layer;
  layer.color = part.fill;
  layer.subpaths = TraceMask(mask, cv::Point2d(0, 0), TraceOptions{}, hires ? view.supersample : 1, frame);
  layer.pixels = cv::countNonZero(view.labels == label);
  if (!layer.subpaths.empty()) out.layers.push_back(std::move(layer));
  return out;
}

}  // namespace

VectorView TraceLineView(const ViewRender& view, const LineDrawing& lines, const LineOptions& options,
                         const PathFrame& frame, double pixels_per_unit) {
  VectorView out;
  out.size = view.labels.cols;
  out.frame = frame;
  if (view.labels.empty()) return out;
  // Steps: what each part is in this view; the bodies under the lines and who is in front; per
  // visible part, its lines; the parts back to front as stroked paths.
  const double view_px_per_unit = 1.0 / frame.units_per_pixel;
  const std::vector<LinePart> parts = ViewRoles(view.labels, lines.parts, view_px_per_unit);
  const cv::Mat body = BodyLabels(view.labels, parts);
  const std::map<int, int> rank = FrontRank(body, view);
  const int decimals = frame.Decimals(2);
  // The input's own view writes the input's strokes back; its creases are not the input's.
  const bool input_view = view.from_input && !lines.input_strokes.empty() && view.view.pitch == 0 &&
                          std::fmod(std::abs(view.view.yaw), 360.0) == 0;

  std::map<int, std::vector<TracedLine>> traced;
  const double width0_px = (parts.empty() ? 1.0 : parts[0].stroke.width) * view_px_per_unit;
  const cv::Mat crease = input_view ? cv::Mat() : CreaseMask(body, view.depth, pixels_per_unit, options.crease_degrees, 0.5 * width0_px);
  for (const auto& [label, r] : rank) {
    const double width_px = RoleOf(parts, label).stroke.width * view_px_per_unit;
    traced[label] = BodyOutline(body, label, rank, 0.25 * width_px);
    if (input_view) continue;
    for (TracedLine& line : BodyCreases(crease, body, label, width_px)) traced[label].push_back(std::move(line));
  }
  std::set<int> strokes_visible;
  for (int y = 0; y < view.labels.rows; ++y) {
    const uint16_t* l = view.labels.ptr<uint16_t>(y);
    for (int x = 0; x < view.labels.cols; ++x)
      if (l[x] && RoleOf(parts, l[x]).role != LineRole::kBody && RoleOf(parts, l[x]).role != LineRole::kFill) strokes_visible.insert(l[x]);
  }
  for (int label : strokes_visible) {
    const double width_px = RoleOf(parts, label).stroke.width * view_px_per_unit;
    // Thinning costs per pixel of the image it is given: the part's box with a pixel of margin.
    const cv::Mat mask = view.labels == label;
    const cv::Rect box = (cv::boundingRect(mask) - cv::Point(1, 1) + cv::Size(2, 2)) & cv::Rect(0, 0, mask.cols, mask.rows);
    for (TracedLine& line : CentreLines(mask(box).clone(), options.min_branch_widths * width_px, width_px)) {
      for (cv::Point2f& p : line.points) p += cv::Point2f(float(box.x), float(box.y));
      traced[label].push_back(std::move(line));
    }
  }

  const std::vector<int> order = PartOrder(view);
  if (input_view) {
    std::vector<PartVector> filled;
    for (int label : order)
      if (RoleOf(parts, label).role == LineRole::kFill) {
        PartVector fill = FilledPart(view, label, RoleOf(parts, label), frame);
        if (!fill.layers.empty()) filled.push_back(std::move(fill));
      }
    return InputStrokeView(view, lines.input_strokes, traced, std::move(filled), order, frame);
  }
  for (int label : order) {
    const LinePart& part = RoleOf(parts, label);
    if (part.role == LineRole::kFill) {
      PartVector filled = FilledPart(view, label, part, frame);
      if (!filled.layers.empty()) out.parts.push_back(std::move(filled));
      continue;
    }
    auto it = traced.find(label);
    if (it == traced.end() || it->second.empty()) continue;
    StrokeLayer stroke;
    stroke.color = part.stroke.color;
    stroke.opacity = part.stroke.opacity;
    stroke.width = part.stroke.width;
    stroke.linecap = part.stroke.linecap;
    stroke.linejoin = part.stroke.linejoin;
    const double width_px = part.stroke.width * view_px_per_unit;
    for (const TracedLine& line : it->second) {
      const Polyline simple = SmoothAndSimplify(line, options.smooth_widths * width_px, options.simplify_px);
      if (!simple.empty()) stroke.subpaths.push_back(PathData(simple, line.closed, frame, decimals));
    }
    PartVector vector;
    vector.label = label;
    vector.strokes.push_back(std::move(stroke));
    out.parts.push_back(std::move(vector));
  }
  return out;
}

}  // namespace svg360
