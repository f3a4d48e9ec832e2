// View 0 of the line path as the input's own strokes (issue 40 §2, issue 36 §4).
#include "svg360/lines/input_strokes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "svg360/svg/shape_outline.h"
#include "svg360/svg/style.h"
#include "svg360/svg/transform.h"
#include "svg360/vectorize/trace.h"

namespace svg360::lines_internal {

namespace {

bool Declares(const std::string& value) { return !value.empty() && value != "none" && value != "inherit"; }

// What keeps `element`'s stroke from being written back as its outline with a plain stroke:
// a clip, mask or filter on it or an ancestor, dashes or a miter limit it inherits, a
// non-scaling stroke. "" when nothing does.
std::string UnmodelledStroke(const pugi::xml_node& element, const std::string& linejoin) {
  bool dashes_seen = false, limit_seen = false;
  for (pugi::xml_node n = element; n && n.type() == pugi::node_element; n = n.parent()) {
    for (const char* property : {"clip-path", "mask", "filter"})
      if (Declares(DeclaredProperty(n, property))) return std::string("a ") + property + " on <" + LocalName(n) + ">";
    const std::string dashes = DeclaredProperty(n, "stroke-dasharray");
    if (!dashes_seen && !dashes.empty() && dashes != "inherit") {
      if (dashes != "none") return "dashes (stroke-dasharray)";
      dashes_seen = true;
    }
    const std::string limit = DeclaredProperty(n, "stroke-miterlimit");
    if (!limit_seen && !limit.empty() && limit != "inherit") {
      const bool mitred = linejoin == "miter" || linejoin == "miter-clip" || linejoin == "arcs";
      if (mitred && std::strtod(limit.c_str(), nullptr) != 4.0) return "a stroke-miterlimit other than 4";
      limit_seen = true;
    }
  }
  if (DeclaredProperty(element, "vector-effect") == "non-scaling-stroke") return "a non-scaling stroke";
  return "";
}

// The scale of a similarity (rotation, uniform scale, mirror), or nullopt for a skew or a
// non-uniform scale, under which a stroke's width is not one number.
std::optional<double> SimilarityScale(const Affine2& m) {
  const double scale = std::sqrt(std::abs(m.Determinant()));
  const double tolerance = 1e-6 * std::max(scale, 1e-12);
  const bool rotation = std::abs(m.a - m.d) <= tolerance && std::abs(m.b + m.c) <= tolerance;
  const bool mirror = std::abs(m.a + m.d) <= tolerance && std::abs(m.b - m.c) <= tolerance;
  if (scale <= 0 || (!rotation && !mirror)) return std::nullopt;
  return scale;
}

PathPoint Mapped(const Affine2& m, PathPoint p) {
  const cv::Point2d q = m.Apply(p.x, p.y);
  return {q.x, q.y};
}

std::vector<CubicContour> MappedContours(std::vector<CubicContour> contours, const Affine2& m) {
  for (CubicContour& c : contours) {
    c.start = Mapped(m, c.start);
    for (CubicSegment& s : c.segments) s = {Mapped(m, s.control1), Mapped(m, s.control2), Mapped(m, s.end)};
  }
  return contours;
}

// One input part as an InputStroke, or nullopt with `why` set when it cannot be one.
std::optional<InputStroke> InputStrokeOf(const Part& part, const pugi::xml_node& node, std::string& why) {
  auto refuse = [&](const std::string& what) -> std::optional<InputStroke> {
    why = part.id + ": " + what;
    return std::nullopt;
  };
  std::string what = UnmodelledStroke(node, part.stroke_linejoin);
  if (!what.empty()) return refuse(what);
  const std::optional<Affine2> to_root = ElementToRoot(node, what);
  if (!to_root) return refuse(what);
  const std::optional<double> scale = SimilarityScale(*to_root);
  if (!scale) return refuse("a skewed or unevenly scaled transform");
  std::optional<std::vector<CubicContour>> outline = ShapeOutline(node, what);
  if (!outline) return refuse(what);
  InputStroke stroke;
  stroke.element = part.id;
  stroke.stroke = {*part.stroke, part.stroke_opacity, part.stroke_width * *scale, part.stroke_linecap, part.stroke_linejoin};
  stroke.contours = MappedContours(std::move(*outline), *to_root);
  return stroke;
}

}  // namespace

std::vector<InputStroke> CollectInputStrokes(const Drawing& drawing, bool fills_kept, std::string& why) {
  std::map<std::string, pugi::xml_node> nodes;
  for (const DrawableElement& e : drawing.doc.Drawables(PartMode::kElements)) nodes[e.id] = e.node;
  std::vector<InputStroke> strokes;
  for (const Part& part : drawing.parts) {
    const bool filled = part.fill.kind != Paint::Kind::kNone;
    if (fills_kept && filled && !part.stroke) continue;  // drawn as a filled part (LineRole::kFill)
    std::string what;
    if (part.color_measured) what = "a <style> sheet sets what it draws";
    else if (part.markers) what = "it draws markers";
    else if (filled) what = part.stroke ? "it is filled and stroked" : "it is filled (--style lines outlines it)";
    else if (!part.stroke) what = "its stroke is not a plain colour";
    else if (!nodes.count(part.id)) what = "it is not one element";
    if (!what.empty()) {
      why = part.id + ": " + what;
      return {};
    }
    std::optional<InputStroke> stroke = InputStrokeOf(part, nodes.at(part.id), why);
    if (!stroke) return {};
    strokes.push_back(std::move(*stroke));
  }
  if (strokes.empty()) why = "no stroked element";
  return strokes;
}

namespace {

// ---- sharing the outlines out among the parts ----

// Per view pixel, the label of the nearest pixel of a traced line; empty when nothing is traced.
cv::Mat NearestOwner(cv::Size size, const std::map<int, std::vector<TracedLine>>& traced) {
  cv::Mat free(size, CV_8U, cv::Scalar(255)), owner(size, CV_16U, cv::Scalar(0));
  auto pixel = [](cv::Point2f p) { return cv::Point(int(std::floor(p.x)), int(std::floor(p.y))); };
  for (const auto& [label, lines] : traced) {
    for (const TracedLine& line : lines) {
      const size_t n = line.points.size();
      for (size_t k = 0; k < n; ++k) {
        const size_t next = k + 1 < n ? k + 1 : (line.closed ? 0 : k);
        cv::line(free, pixel(line.points[k]), pixel(line.points[next]), cv::Scalar(0));
        cv::line(owner, pixel(line.points[k]), pixel(line.points[next]), cv::Scalar(label));
      }
    }
  }
  if (cv::countNonZero(free) == static_cast<int>(free.total())) return {};
  cv::Mat distance, nearest;
  cv::distanceTransform(free, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  double most = 0;
  cv::minMaxLoc(nearest, nullptr, &most);
  std::vector<uint16_t> label_of(static_cast<size_t>(most) + 1, 0);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (!free.at<uint8_t>(y, x)) label_of[nearest.at<int>(y, x)] = owner.at<uint16_t>(y, x);
  cv::Mat out(size, CV_16U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) out.at<uint16_t>(y, x) = label_of[nearest.at<int>(y, x)];
  return out;
}

PathPoint Lerp(PathPoint a, PathPoint b, double t) { return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t}; }

// One segment of a contour with the point it starts from.
struct Segment {
  PathPoint from;
  CubicSegment cubic;
  bool line = false;  // written as L (its controls on its ends, as ParsePathData gives lines)
  PathPoint At(double t) const {
    const PathPoint a = Lerp(from, cubic.control1, t), b = Lerp(cubic.control1, cubic.control2, t),
                    c = Lerp(cubic.control2, cubic.end, t);
    return Lerp(Lerp(a, b, t), Lerp(b, c, t), t);
  }
  // The part between t0 and t1 (de Casteljau), as a segment of its own.
  Segment Between(double t0, double t1) const {
    if (line) return {At(t0), {At(t0), At(t1), At(t1)}, true};
    auto split_left = [](PathPoint p0, PathPoint p1, PathPoint p2, PathPoint p3, double t) {
      const PathPoint a = Lerp(p0, p1, t), b = Lerp(p1, p2, t), c = Lerp(p2, p3, t), d = Lerp(a, b, t), e = Lerp(b, c, t);
      return std::array<PathPoint, 4>{p0, a, d, Lerp(d, e, t)};
    };
    // [0, t1], then its part from t0 / t1 on: the reversed left split of the reversed curve.
    const auto left = split_left(from, cubic.control1, cubic.control2, cubic.end, t1);
    const double u = t1 > 0 ? t0 / t1 : 0;
    const auto tail = split_left(left[3], left[2], left[1], left[0], 1 - u);
    return {tail[3], {tail[2], tail[1], tail[0]}, false};
  }
};

std::vector<Segment> Segments(const CubicContour& c) {
  std::vector<Segment> out;
  PathPoint at = c.start;
  for (const CubicSegment& s : c.segments) {
    const bool line = s.control1.x == at.x && s.control1.y == at.y && s.control2.x == s.end.x && s.control2.y == s.end.y;
    out.push_back({at, s, line});
    at = s.end;
  }
  if (c.closed && (at.x != c.start.x || at.y != c.start.y)) out.push_back({at, {at, c.start, c.start}, true});
  return out;
}

// A point along a contour: segment index plus the parameter within it.
struct Sample {
  double position = 0;  // segment + t
  double length_px = 0;  // of the contour this sample stands for
  int label = 0;
};

std::vector<Sample> SampleContour(const std::vector<Segment>& segments, const cv::Mat& owner, const PathFrame& frame) {
  std::vector<Sample> samples;
  auto to_px = [&](PathPoint p) {
    const int x = static_cast<int>(std::floor((p.x - frame.origin_x) / frame.units_per_pixel));
    const int y = static_cast<int>(std::floor((p.y - frame.origin_y) / frame.units_per_pixel));
    return cv::Point(std::clamp(x, 0, owner.cols - 1), std::clamp(y, 0, owner.rows - 1));
  };
  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& g = segments[s];
    const double polygon = std::hypot(g.cubic.control1.x - g.from.x, g.cubic.control1.y - g.from.y) +
                           std::hypot(g.cubic.control2.x - g.cubic.control1.x, g.cubic.control2.y - g.cubic.control1.y) +
                           std::hypot(g.cubic.end.x - g.cubic.control2.x, g.cubic.end.y - g.cubic.control2.y);
    const double length_px = polygon / frame.units_per_pixel;
    const int n = std::clamp(static_cast<int>(std::ceil(length_px)), 1, 4096);
    for (int j = 0; j < n; ++j) {
      const double t = (j + 0.5) / n;
      samples.push_back({double(s) + t, length_px / n, owner.at<uint16_t>(to_px(g.At(t)))});
    }
  }
  return samples;
}

// A run of samples with one label: [first, last] (indices, last < first where it wraps).
struct Run {
  size_t first = 0, last = 0;
  int label = 0;
  double length_px = 0;
};

std::vector<Run> Runs(const std::vector<Sample>& samples, bool closed) {
  std::vector<Run> runs;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (runs.empty() || runs.back().label != samples[i].label) runs.push_back({i, i, samples[i].label, 0});
    runs.back().last = i;
    runs.back().length_px += samples[i].length_px;
  }
  if (closed && runs.size() > 1 && runs.front().label == runs.back().label) {  // one run across the start
    runs.front().first = runs.back().first;
    runs.front().length_px += runs.back().length_px;
    runs.pop_back();
  }
  return runs;
}

// Runs shorter than `min_px` (where a junction's lines meet) join the longer of their neighbours,
// shortest first, until none is left or one run holds the contour.
void MergeShortRuns(std::vector<Run>& runs, bool closed, double min_px) {
  while (runs.size() > 1) {
    size_t k = 0;
    for (size_t i = 1; i < runs.size(); ++i)
      if (runs[i].length_px < runs[k].length_px) k = i;
    if (runs[k].length_px >= min_px) return;
    const size_t n = runs.size();
    const bool has_prev = closed || k > 0, has_next = closed || k + 1 < n;
    const size_t prev = (k + n - 1) % n, next = (k + 1) % n;
    const bool into_prev = has_prev && (!has_next || runs[prev].length_px >= runs[next].length_px);
    const size_t into = into_prev ? prev : next;
    if (into_prev) runs[into].last = runs[k].last;
    else runs[into].first = runs[k].first;
    runs[into].length_px += runs[k].length_px;
    runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(k));
    // Neighbours that now agree become one run (round the start too, on a closed contour).
    for (size_t i = 0; i + 1 < runs.size();) {
      if (runs[i].label != runs[i + 1].label) {
        ++i;
        continue;
      }
      runs[i].last = runs[i + 1].last;
      runs[i].length_px += runs[i + 1].length_px;
      runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(i + 1));
    }
    if (closed && runs.size() > 1 && runs.front().label == runs.back().label) {
      runs.front().first = runs.back().first;
      runs.front().length_px += runs.back().length_px;
      runs.pop_back();
    }
  }
}

// Where the contour is cut between sample a and the next sample b: halfway between them inside
// one segment; across a vertex, inside b's segment halfway to its first sample, so the join at
// the vertex stays in one piece.
double CutBetween(const Sample& a, const Sample& b) {
  const double sa = std::floor(a.position), sb = std::floor(b.position);
  if (sa == sb) return 0.5 * (a.position + b.position);
  return sb + 0.5 * (b.position - sb);
}

// Path data for the contour between positions `from` and `to` (to > from; positions past the
// last segment wrap round a closed contour).
std::string PieceData(const std::vector<Segment>& segments, double from, double to, bool close, int decimals) {
  const size_t n = segments.size();
  std::string d;
  auto xy = [&](PathPoint p) { return FormatNumber(p.x, decimals) + " " + FormatNumber(p.y, decimals); };
  for (size_t s = static_cast<size_t>(std::floor(from)); double(s) < to; ++s) {
    const double t0 = std::max(from - double(s), 0.0), t1 = std::min(to - double(s), 1.0);
    if (t1 <= t0) continue;
    const Segment piece = segments[s % n].Between(t0, t1);
    if (d.empty()) d = "M" + xy(piece.from);
    d += piece.line ? "L" + xy(piece.cubic.end)
                    : "C" + xy(piece.cubic.control1) + " " + xy(piece.cubic.control2) + " " + xy(piece.cubic.end);
  }
  if (close) d += "Z";
  return d;
}

// One contour cut into its parts' pieces: label -> path data.
std::vector<std::pair<int, std::string>> ContourPieces(const CubicContour& contour, const cv::Mat& owner,
                                                       const PathFrame& frame, double width_px, int decimals) {
  const std::vector<Segment> segments = Segments(contour);
  if (segments.empty()) return {};
  const std::vector<Sample> samples = SampleContour(segments, owner, frame);
  std::vector<Run> runs = Runs(samples, contour.closed);
  MergeShortRuns(runs, contour.closed, 0.5 * width_px);
  const double end = double(segments.size());
  if (runs.size() == 1) return {{runs[0].label, PieceData(segments, 0, end, contour.closed, decimals)}};
  std::vector<std::pair<int, std::string>> pieces;
  for (size_t k = 0; k < runs.size(); ++k) {
    const Run& run = runs[k];
    const bool first_open = !contour.closed && k == 0, last_open = !contour.closed && k + 1 == runs.size();
    const size_t before = (run.first + samples.size() - 1) % samples.size();
    double from = first_open ? 0 : CutBetween(samples[before], samples[run.first]);
    double to = last_open ? end : CutBetween(samples[run.last], samples[(run.last + 1) % samples.size()]);
    if (to <= from) to += end;  // round the start of a closed contour
    std::string d = PieceData(segments, from, to, false, decimals);
    if (!d.empty()) pieces.push_back({run.label, std::move(d)});
  }
  return pieces;
}

}  // namespace

VectorView InputStrokeView(const ViewRender& view, const std::vector<InputStroke>& strokes,
                           const std::map<int, std::vector<TracedLine>>& traced, std::vector<PartVector> filled,
                           const std::vector<int>& order, const PathFrame& frame) {
  VectorView out;
  out.size = view.labels.cols;
  out.frame = frame;
  const cv::Mat owner = NearestOwner(view.labels.size(), traced);
  // label -> stroke index -> pieces
  std::map<int, std::map<size_t, std::vector<std::string>>> pieces;
  const int decimals = frame.Decimals(2);
  if (!owner.empty()) {
    for (size_t e = 0; e < strokes.size(); ++e) {
      const double width_px = strokes[e].stroke.width / frame.units_per_pixel;
      for (const CubicContour& contour : strokes[e].contours)
        for (auto& [label, d] : ContourPieces(contour, owner, frame, width_px, decimals)) pieces[label][e].push_back(std::move(d));
    }
  }
  std::map<int, PartVector> fills;
  for (PartVector& f : filled) fills[f.label] = std::move(f);
  for (int label : order) {
    if (auto f = fills.find(label); f != fills.end()) {
      out.parts.push_back(std::move(f->second));
      continue;
    }
    auto p = pieces.find(label);
    if (p == pieces.end()) continue;
    PartVector part;
    part.label = label;
    // One path per stroke: opaque pieces of elements stroked alike share one (overlaps look
    // the same painted once); translucent ones keep their element's own path.
    for (auto& [e, subpaths] : p->second) {
      const LineStroke& s = strokes[e].stroke;
      auto same = [&](const StrokeLayer& l) {
        return s.opacity == 1 && l.opacity == 1 && l.color == s.color && l.width == s.width && l.linecap == s.linecap &&
               l.linejoin == s.linejoin;
      };
      auto it = std::find_if(part.strokes.begin(), part.strokes.end(), same);
      if (it == part.strokes.end()) {
        part.strokes.push_back({s.color, s.opacity, s.width, s.linecap, s.linejoin, std::move(subpaths)});
      } else {
        for (std::string& d : subpaths) it->subpaths.push_back(std::move(d));
      }
    }
    out.parts.push_back(std::move(part));
  }
  return out;
}

}  // namespace svg360::lines_internal
