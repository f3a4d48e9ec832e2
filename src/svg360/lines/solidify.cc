// The input side of the line path: from strokes to solid bodies and the lines they carry.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/lines/input_strokes.h"
#include "svg360/lines/lines.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

namespace svg360 {

void LineOptions::Check() const {
  CheckOption(min_stroke_ink > 0 && min_stroke_ink <= 1, "lines.min_stroke_ink", "must be in (0, 1]");
  CheckOption(min_body_area_widths >= 0, "lines.min_body_area_widths", "must be >= 0");
  CheckOption(min_branch_widths >= 0, "lines.min_branch_widths", "must be >= 0");
  CheckOption(crease_degrees >= 0 && crease_degrees < 180, "--crease-degrees", "must be in [0, 180)");
  CheckOption(simplify_px >= 0 && simplify_px <= 10, "lines.simplify_px", "must be in [0, 10]");
  CheckOption(smooth_widths >= 0 && smooth_widths <= 1, "lines.smooth_widths", "must be in [0, 1]");
}

nlohmann::json LineDrawing::ToJson() const {
  nlohmann::json roles = nlohmann::json::array();
  for (const LinePart& p : parts) {
    nlohmann::json j = {{"role", ToString(p.role)}, {"element", p.element}};
    if (p.role == LineRole::kFill) {  // a filled element: drawn filled, not stroked
      j["fill"] = ToHex(p.fill);
      j["fill_opacity"] = p.fill_opacity;
    } else {
      j.update({{"stroke", ToHex(p.stroke.color)}, {"stroke_width", p.stroke.width}, {"linecap", p.stroke.linecap},
                {"linejoin", p.stroke.linejoin}});
    }
    if (p.role == LineRole::kDecal) j["host"] = p.host;
    roles.push_back(std::move(j));
  }
  // View 0: the input's own strokes, or traced like every view and why.
  const std::string view_zero = input_strokes.empty() ? "traced lines (" + input_strokes_why + ")" : "the input's strokes";
  return {{"stroke_ink", stroke_ink}, {"stroke_width_px", width_px}, {"input_paths", input_paths}, {"view_zero", view_zero},
          {"parts", roles}};
}

namespace {

bool IsStrokeOnly(const Part& part) { return part.fill.kind == Paint::Kind::kNone && part.stroke.has_value() && !part.markers; }

// The ink: where the drawing paints at least half opaque.
cv::Mat InkMask(const cv::Mat& raster) { return AlphaMask(raster, 128); }

// The stroke width in raster pixels: the median over the stroke-only elements, by area.
double StrokeWidthPx(const Drawing& drawing) {
  std::vector<std::pair<double, int64_t>> widths;
  for (const Part& p : drawing.parts)
    if (IsStrokeOnly(p) && p.stroke_width > 0) widths.push_back({p.stroke_width * drawing.canvas.scale, p.visible_area});
  if (widths.empty()) return 1.0;
  std::sort(widths.begin(), widths.end());
  int64_t total = 0, seen = 0;
  for (const auto& w : widths) total += w.second;
  for (const auto& w : widths) {
    seen += w.second;
    if (2 * seen >= total) return std::max(1.0, w.first);
  }
  return std::max(1.0, widths.back().first);
}

// The regions the strokes enclose: 4-connected components of non-ink pixels that do not touch
// the raster's border and hold at least `min_area` pixels (smaller ones join the ink).
// Returns CV_32S labels 1..n (0 = ink or outside) and sets `count`.
cv::Mat EnclosedRegions(cv::Mat& ink, double min_area, int& count) {
  cv::Mat components, stats, centroids;
  const int n = cv::connectedComponentsWithStats(ink == 0, components, stats, centroids, 4, CV_32S);
  std::vector<int> relabel(n, 0);
  count = 0;
  for (int c = 1; c < n; ++c) {
    const int x = stats.at<int>(c, cv::CC_STAT_LEFT), y = stats.at<int>(c, cv::CC_STAT_TOP);
    const int w = stats.at<int>(c, cv::CC_STAT_WIDTH), h = stats.at<int>(c, cv::CC_STAT_HEIGHT);
    const bool touches_border = x == 0 || y == 0 || x + w == ink.cols || y + h == ink.rows;
    if (touches_border) continue;
    if (stats.at<int>(c, cv::CC_STAT_AREA) < min_area) {
      relabel[c] = -1;  // a sliver: ink
      continue;
    }
    relabel[c] = ++count;
  }
  cv::Mat regions(ink.size(), CV_32S, cv::Scalar(0));
  for (int y = 0; y < ink.rows; ++y) {
    const int* src = components.ptr<int>(y);
    int* dst = regions.ptr<int>(y);
    uint8_t* k = ink.ptr<uint8_t>(y);
    for (int x = 0; x < ink.cols; ++x) {
      const int r = relabel[src[x]];
      if (r > 0) dst[x] = r;
      if (r < 0) k[x] = 255;
    }
  }
  return regions;
}

// Per ink pixel, what it is: part of the outline of a region (the half of a stroke nearer to
// that region, where another region or the outside lies within one stroke width across it),
// the outer half of an outline, or a stroke that separates nothing.
struct InkClass {
  cv::Mat body;   // CV_32S: region whose outline this ink pixel is (0: none)
  cv::Mat decal;  // CV_32S: region a stroke separating nothing lies in (0: none)
  cv::Mat free;   // CV_8U: strokes separating nothing, outside every region
};

// Per pixel, the two nearest components (regions 1..count, the outside as 0) and their
// distances. Regions' distances are computed within their box grown by two stroke widths
// (farther, no ink pixel cares).
struct NearestTwo {
  cv::Mat d1, d2;  // CV_32F
  cv::Mat c1, c2;  // CV_32S, -1 = none
};

NearestTwo NearestComponents(const cv::Mat& ink, const cv::Mat& regions, int count, double width_px) {
  const cv::Size size = ink.size();
  NearestTwo n{cv::Mat(size, CV_32F, cv::Scalar(1e9f)), cv::Mat(size, CV_32F, cv::Scalar(1e9f)),
               cv::Mat(size, CV_32S, cv::Scalar(-1)), cv::Mat(size, CV_32S, cv::Scalar(-1))};
  auto offer = [&](int component, const cv::Mat& distance, cv::Rect roi) {
    for (int y = 0; y < roi.height; ++y) {
      const float* d = distance.ptr<float>(y);
      float* a = n.d1.ptr<float>(y + roi.y) + roi.x;
      float* b = n.d2.ptr<float>(y + roi.y) + roi.x;
      int* ca = n.c1.ptr<int>(y + roi.y) + roi.x;
      int* cb = n.c2.ptr<int>(y + roi.y) + roi.x;
      for (int x = 0; x < roi.width; ++x) {
        if (d[x] < a[x]) {
          b[x] = a[x], cb[x] = ca[x];
          a[x] = d[x], ca[x] = component;
        } else if (d[x] < b[x]) {
          b[x] = d[x], cb[x] = component;
        }
      }
    }
  };
  const cv::Mat outside = (ink == 0) & (regions == 0);
  cv::Mat distance;
  cv::distanceTransform(outside == 0, distance, cv::DIST_L2, cv::DIST_MASK_5);
  offer(0, distance, cv::Rect({0, 0}, size));
  const int margin = static_cast<int>(std::ceil(2 * width_px)) + 2;
  for (int r = 1; r <= count; ++r) {
    const cv::Mat mask = regions == r;
    const cv::Rect roi = (cv::boundingRect(mask) + cv::Point(-margin, -margin) + cv::Size(2 * margin, 2 * margin)) &
                         cv::Rect({0, 0}, size);
    cv::distanceTransform(mask(roi) == 0, distance, cv::DIST_L2, cv::DIST_MASK_5);
    offer(r, distance, roi);
  }
  return n;
}

InkClass ClassifyInk(const cv::Mat& ink, const cv::Mat& regions, int count, double width_px) {
  const cv::Size size = ink.size();
  const NearestTwo n = NearestComponents(ink, regions, count, width_px);
  InkClass c{cv::Mat(size, CV_32S, cv::Scalar(0)), cv::Mat(size, CV_32S, cv::Scalar(0)), cv::Mat(size, CV_8U, cv::Scalar(0))};
  // Across an outline the two sides lie one stroke width apart; the margin absorbs antialiasing.
  const float across = static_cast<float>(width_px + 1.5);
  for (int y = 0; y < size.height; ++y) {
    const uint8_t* k = ink.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!k[x]) continue;
      const int nearest = n.c1.at<int>(y, x);
      if (n.d2.at<float>(y, x) <= across && n.c2.at<int>(y, x) != nearest) {
        if (nearest > 0) c.body.at<int>(y, x) = nearest;  // else: the outer half of an outline
      } else if (nearest > 0) {
        c.decal.at<int>(y, x) = nearest;
      } else {
        c.free.at<uint8_t>(y, x) = 255;
      }
    }
  }
  return c;
}

// `mask` with every hole (a background component not reaching its bounding box's border) filled.
cv::Mat FillHoles(const cv::Mat& mask) {
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat flood = padded.clone();
  cv::floodFill(flood, cv::Point(0, 0), cv::Scalar(255));
  cv::Mat filled = padded | (flood == 0);
  return filled(cv::Rect(1, 1, mask.cols, mask.rows)).clone();
}

// The input part whose ink covers most of `mask` (by the input's part map); 0 when none does.
int MajorityElement(const cv::Mat& part_map, const cv::Mat& mask) {
  std::map<int, int64_t> votes;
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    const uint16_t* l = part_map.ptr<uint16_t>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (m[x] && l[x]) votes[l[x]]++;
  }
  int best = 0;
  int64_t most = 0;
  for (const auto& [label, n] : votes)
    if (n > most) best = label, most = n;
  return best;
}

// One solid part in the making: its mask, what it is and which element's ink made it.
struct SolidPiece {
  cv::Mat mask;  // full raster size, CV_8U
  LineRole role = LineRole::kBody;
  int host_region = 0;  // kDecal
  int region = 0;       // kBody
  int element = 0;      // input part label (1-based) whose ink made it
  int64_t area = 0;
};

// An input element's own ink (its layer at least half opaque), raster-sized.
cv::Mat ElementInk(const Layer& layer, cv::Size size) {
  cv::Mat ink(size, CV_8U, cv::Scalar(0));
  if (layer.roi.area() == 0) return ink;
  cv::Mat alpha;
  cv::extractChannel(layer.rgba, alpha, 3);
  ink(layer.roi).setTo(255, alpha >= 128);
  return ink;
}

// The stroke ink of one class (`mask`: the decals on one body, or the free strokes) as pieces:
// per input element, each connected run of its own ink in the class. Every stroked element so
// keeps its id (a fish-bone's ribs stay ribs, not one blob with their spine) and stays whole
// where another crosses it (its own layer holds the crossing; the part map gives it to the one
// on top). Runs under `min_area` pixels (the seams between ink classes) are left out.
void AddStrokePieces(const cv::Mat& mask, LineRole role, int host, double min_area, const std::vector<Layer>& layers,
                     std::vector<SolidPiece>& pieces) {
  for (size_t e = 0; e < layers.size(); ++e) {
    const cv::Mat own = mask & ElementInk(layers[e], mask.size());
    cv::Mat components, stats, centroids;
    const int n = cv::connectedComponentsWithStats(own, components, stats, centroids, 8, CV_32S);
    for (int c = 1; c < n; ++c) {
      if (stats.at<int>(c, cv::CC_STAT_AREA) < min_area) continue;
      SolidPiece piece;
      piece.mask = components == c;
      piece.role = role;
      piece.host_region = host;
      piece.element = static_cast<int>(e) + 1;
      piece.area = stats.at<int>(c, cv::CC_STAT_AREA);
      pieces.push_back(std::move(piece));
    }
  }
}

// Free stroke pieces that never stray more than 0.9 stroke widths from a body are the outer corners
// of its outline (the round join at a sharp vertex pokes beyond the stroke's two sides), which
// the outline redraws: they are dropped. A line standing out of an outline reaches further.
// Measured on Tabler's icons: the burger bun's corners reach 0.80 widths, home-2's eaves (one
// unit stubs, kept) 1.10, the horse's tail 1.88.
void DropOutlineCorners(std::vector<SolidPiece>& pieces, double width_px) {
  if (pieces.empty()) return;
  cv::Mat bodies(pieces[0].mask.size(), CV_8U, cv::Scalar(0));
  for (const SolidPiece& p : pieces)
    if (p.role == LineRole::kBody) bodies |= p.mask;
  if (cv::countNonZero(bodies) == 0) return;
  cv::Mat distance;
  cv::distanceTransform(bodies == 0, distance, cv::DIST_L2, cv::DIST_MASK_5);
  pieces.erase(std::remove_if(pieces.begin(), pieces.end(),
                              [&](const SolidPiece& p) {
                                if (p.role != LineRole::kFree) return false;  // decals lie on their body
                                double farthest = 0;
                                cv::minMaxLoc(distance, nullptr, &farthest, nullptr, nullptr, p.mask);
                                return farthest < 0.9 * width_px;
                              }),
               pieces.end());
}

// A pale tint of the stroke colour: bodies read as bodies in the rasters and to the lift's
// colour cues, and never as ink.
Rgb BodyTint(Rgb stroke) {
  auto mix = [](uint8_t c) { return static_cast<uint8_t>(std::lround(0.2 * c + 0.8 * 255)); };
  return {mix(stroke.r), mix(stroke.g), mix(stroke.b)};
}

// The pieces as the drawing's parts and layers, bodies first (outer before the ones they hold),
// then decals, then free strokes; ids are the making element's, suffixed where taken.
// The elements that are filled and not stroked, each a kFill piece over the pixels it shows
// (the part map's), taken out of `ink` so that the strokes alone make bodies and lines.
std::vector<SolidPiece> FillPieces(const Drawing& drawing, cv::Mat& ink) {
  std::vector<SolidPiece> fills;
  for (const Part& part : drawing.parts) {
    if (part.fill.kind == Paint::Kind::kNone || part.stroke) continue;
    SolidPiece piece;
    piece.mask = (drawing.part_map == part.label) & ink;
    piece.area = cv::countNonZero(piece.mask);
    if (piece.area == 0) continue;
    piece.role = LineRole::kFill;
    piece.element = part.label;
    ink.setTo(0, piece.mask);
    fills.push_back(std::move(piece));
  }
  return fills;
}

void ReplaceParts(Drawing& drawing, std::vector<SolidPiece>& pieces, const std::vector<Part>& input_parts,
                  LineDrawing& lines) {
  std::stable_sort(pieces.begin(), pieces.end(), [](const SolidPiece& a, const SolidPiece& b) {
    if (a.role != b.role) return static_cast<int>(a.role) < static_cast<int>(b.role);
    return a.role == LineRole::kBody && a.area > b.area;
  });
  std::map<int, int> label_of_region;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (pieces[i].role == LineRole::kBody) label_of_region[pieces[i].region] = static_cast<int>(i) + 1;

  drawing.parts.clear();
  drawing.layers.clear();
  lines.parts.clear();
  std::set<std::string> taken;
  cv::Mat raster(drawing.raster.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
  for (size_t i = 0; i < pieces.size(); ++i) {
    const SolidPiece& piece = pieces[i];
    const Part& element = input_parts.at(std::max(1, piece.element) - 1);
    Part part;
    part.label = static_cast<int>(i) + 1;
    part.paint_order = static_cast<int>(i);
    part.tag = element.tag;
    part.id = element.id;
    part.name = element.name;
    for (int k = 2; taken.count(part.id); ++k) {
      part.id = element.id + "-" + std::to_string(k);
      part.name = element.name + "-" + std::to_string(k);
    }
    taken.insert(part.id);
    LineStroke stroke{element.stroke.value_or(element.color), element.stroke_opacity,
                      element.stroke_width > 0 ? element.stroke_width : 1.0, element.stroke_linecap,
                      element.stroke_linejoin};
    part.fill.kind = Paint::Kind::kColor;
    part.color = piece.role == LineRole::kBody ? BodyTint(stroke.color) : piece.role == LineRole::kFill ? element.color : stroke.color;
    part.fill.color = part.color;
    part.bbox = cv::boundingRect(piece.mask);
    part.coverage_area = cv::countNonZero(piece.mask);
    raster.setTo(cv::Scalar(part.color.r, part.color.g, part.color.b, 255), piece.mask);
    Layer layer;
    layer.roi = part.bbox;
    layer.rgba = cv::Mat(part.bbox.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
    layer.rgba.setTo(cv::Scalar(part.color.r, part.color.g, part.color.b, 255), piece.mask(part.bbox));
    drawing.parts.push_back(part);
    drawing.layers.push_back(std::move(layer));

    LinePart line;
    line.role = piece.role;
    line.host = piece.role == LineRole::kDecal ? label_of_region[piece.host_region] : 0;
    line.stroke = stroke;
    line.fill = element.color;
    line.fill_opacity = element.opacity;
    line.element = element.id;
    lines.parts.push_back(line);
  }
  drawing.raster = raster;
  FinishDrawing(drawing);
}

}  // namespace

double StrokeInkFraction(const Drawing& drawing) {
  int64_t stroke = 0, all = 0;
  for (const Part& p : drawing.parts) {
    all += p.visible_area;
    if (IsStrokeOnly(p)) stroke += p.visible_area;
  }
  return all > 0 ? double(stroke) / double(all) : 0.0;
}

bool UsesLinePath(const Drawing& drawing, const LineOptions& options) {
  switch (options.style) {
    case DrawingStyle::kFills: return false;
    case DrawingStyle::kLines: return true;
    case DrawingStyle::kAuto: return StrokeInkFraction(drawing) >= options.min_stroke_ink;
  }
  return false;
}

LineDrawing SolidifyLines(Drawing& drawing, const LineOptions& options) {
  options.Check();
  LineDrawing lines;
  lines.active = true;
  lines.stroke_ink = StrokeInkFraction(drawing);
  lines.width_px = StrokeWidthPx(drawing);
  for (const Part& p : drawing.parts) lines.input_paths += p.stroke.has_value();
  lines.input_raster = drawing.raster.clone();
  drawing.solidified_lines = true;
  if (drawing.parts.empty()) return lines;
  lines.input_strokes = lines_internal::CollectInputStrokes(drawing, options.style == DrawingStyle::kAuto, lines.input_strokes_why);
  if (lines.input_strokes.empty()) spdlog::debug("lines: view 0 traces its lines: {}", lines.input_strokes_why);

  // Steps: the ink and the regions it encloses; what each ink pixel is; one piece per body and
  // per run of stroke that separates nothing; the pieces as the drawing's parts.
  const double w = lines.width_px;
  cv::Mat ink = InkMask(drawing.raster);
  // Filled elements among the strokes keep their fills (auto only: --style lines outlines them).
  std::vector<SolidPiece> fills;
  if (options.style == DrawingStyle::kAuto) fills = FillPieces(drawing, ink);
  int count = 0;
  const cv::Mat regions = EnclosedRegions(ink, options.min_body_area_widths * w * w, count);
  const InkClass ink_class = ClassifyInk(ink, regions, count, w);

  std::vector<SolidPiece> pieces;
  for (int r = 1; r <= count; ++r) {
    SolidPiece body;
    const cv::Mat outline = ink_class.body == r;
    body.mask = FillHoles((regions == r) | outline | (ink_class.decal == r));
    body.region = r;
    body.element = MajorityElement(drawing.part_map, outline);
    body.area = cv::countNonZero(body.mask);
    if (body.element == 0) body.element = MajorityElement(drawing.part_map, body.mask);
    pieces.push_back(std::move(body));
  }
  // Fragments under a third of a stroke's square are the seams between ink classes; a dot (a
  // zero-length stroke, pi/4 of the square) stays.
  const double min_stroke_area = 0.3 * w * w;
  for (int r = 1; r <= count; ++r)
    AddStrokePieces(ink_class.decal == r, LineRole::kDecal, r, min_stroke_area, drawing.layers, pieces);
  AddStrokePieces(ink_class.free, LineRole::kFree, 0, min_stroke_area, drawing.layers, pieces);
  for (SolidPiece& fill : fills) pieces.push_back(std::move(fill));
  if (pieces.empty()) {
    throw InputError(drawing.doc.source + ": --style lines found no stroke to draw (no ink at " +
                     std::to_string(drawing.size()) + " px)");
  }

  DropOutlineCorners(pieces, w);
  const std::vector<Part> input_parts = drawing.parts;
  ReplaceParts(drawing, pieces, input_parts, lines);
  int bodies = 0;
  for (const LinePart& p : lines.parts) bodies += p.role == LineRole::kBody;
  spdlog::info("lines: {:.0f} % of the ink is stroke ({:.1f} px wide): {} bodies, {} lines", 100 * lines.stroke_ink, w,
               bodies, lines.parts.size() - bodies);
  return lines;
}

}  // namespace svg360
