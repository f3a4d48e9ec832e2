#include "svg360/svg/drawing.h"

#include <spdlog/spdlog.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/progress.h"

namespace svg360 {

namespace {

// Every drawable element rendered alone and cropped (the per-part layers), in parallel: a
// librsvg handle is used by one thread at a time, so each other thread loads the document once.
// Refused, as one at a time would have been, when the layers hold more than `max_bytes`.
std::vector<Layer> RenderLayers(const Document& doc, const SvgRenderer& renderer,
                                const std::vector<DrawableElement>& drawables, size_t max_bytes) {
  std::vector<Layer> layers(drawables.size());
  Progress progress("input: element layers", static_cast<int>(drawables.size()));
  const std::thread::id caller = std::this_thread::get_id();
  tbb::enumerable_thread_specific<std::unique_ptr<SvgRenderer>> others;
  std::atomic<size_t> bytes{0};
  std::atomic<bool> too_many{false};
  tbb::parallel_for(size_t(0), drawables.size(), [&](size_t i) {
    if (too_many.load(std::memory_order_relaxed)) return;
    const SvgRenderer* here = &renderer;
    if (std::this_thread::get_id() != caller) {
      std::unique_ptr<SvgRenderer>& own = others.local();
      if (!own) own = std::make_unique<SvgRenderer>(doc, renderer.transform().size);
      here = own.get();
    }
    Layer& layer = layers[i];
    layer.rgba = here->RenderElement(drawables[i].id, layer.roi);
    // Past the limit for the layers rendered so far, the sum over all of them is past it too.
    const size_t size = layer.rgba.total() * layer.rgba.elemSize();
    if (bytes.fetch_add(size) + size > max_bytes) too_many = true;
    progress.Tick();
  });
  if (too_many) {
    throw InputError(doc.source + ": its element layers need more than " + std::to_string(max_bytes >> 20) +
                     " MiB (limit --max-memory)");
  }
  return layers;
}

// The element's gradient geometry where it draws what librsvg drew (its layer), else nothing.
std::optional<GradientGeometry> CheckedGradient(const Document& doc, const DrawableElement& element, const Paint& fill,
                                                const SvgRenderer& renderer, double opacity, const Layer& layer) {
  std::string why;
  std::optional<GradientGeometry> geometry = ResolveGradientGeometry(doc, element.node, fill, element.id, renderer, why);
  if (!geometry) return std::nullopt;
  const GradientMatch match = MatchGradient(*geometry, opacity, layer.rgba, layer.roi);
  if (match.pixels == 0 || match.mean_delta_e > kGradientMatchDeltaE || match.mean_alpha_error > kGradientMatchAlpha) {
    spdlog::info("{}: {}'s gradient is drawn as bands: as geometry it is off by mean CIEDE2000 {:.2f}, alpha {:.1f}",
                 doc.source, element.id, match.mean_delta_e, match.mean_alpha_error);
    return std::nullopt;
  }
  return geometry;
}

// An <image> element copied as the views write it: its placement and its data, nothing else.
std::string ImageElementText(const pugi::xml_node& element) {
  pugi::xml_document copy;
  pugi::xml_node image = copy.append_child("image");
  for (const char* name : {"x", "y", "width", "height", "preserveAspectRatio", "href", "xlink:href", "image-rendering"})
    if (pugi::xml_attribute a = element.attribute(name)) image.append_attribute(name) = a.value();
  std::ostringstream text;
  copy.save(text, "", pugi::format_raw | pugi::format_no_declaration);
  return text.str();
}

// The element drawn as an image through its transforms where that draws what librsvg drew (its
// layer), else nothing: a document of the copy alone under the element's map to the root,
// rendered on the same canvas, against the layer.
std::optional<Part::EmbeddedImage> CheckedImage(const Document& doc, const DrawableElement& element,
                                                const SvgRenderer& renderer, double opacity, const Layer& layer) {
  std::string why;
  const std::optional<Affine2> to_root = ElementToRoot(element.node, why);
  if (!to_root || layer.rgba.empty()) return std::nullopt;
  Part::EmbeddedImage image{ImageElementText(element.node), CanvasAffine(renderer.transform()) * *to_root};
  const Affine2& m = *to_root;
  char head[512];
  std::snprintf(head, sizeof head,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" viewBox=\"%.17g %.17g "
                "%.17g %.17g\"><g transform=\"matrix(%.17g %.17g %.17g %.17g %.17g %.17g)\">",
                doc.view_x, doc.view_y, doc.view_width, doc.view_height, m.a, m.b, m.c, m.d, m.e, m.f);
  const std::string text = head + image.element + "</g></svg>";
  const cv::Mat drawn = SvgRenderer(ParseSvg(text, doc.source, LoadOptions{}), renderer.transform()).RenderDocument();
  const cv::Mat mine = drawn(layer.roi);
  double alpha = 0;
  std::vector<Rgb> drawn_colors, layer_colors;
  for (int y = 0; y < mine.rows; ++y) {
    for (int x = 0; x < mine.cols; ++x) {
      const cv::Vec4b a = mine.at<cv::Vec4b>(y, x), b = layer.rgba.at<cv::Vec4b>(y, x);
      alpha += std::abs(a[3] * opacity - b[3]);
      if (b[3] < 32) continue;  // a nearly clear pixel's straight colour is rounding noise
      drawn_colors.push_back({a[0], a[1], a[2]});
      layer_colors.push_back({b[0], b[1], b[2]});
    }
  }
  const double delta_e = MeanDeltaE2000(drawn_colors, layer_colors);
  alpha /= double(mine.total());
  if (drawn_colors.empty() || delta_e > kGradientMatchDeltaE || alpha > kGradientMatchAlpha) {
    spdlog::info("{}: {}'s image is traced as colours: drawn as an image it is off by mean CIEDE2000 {:.2f}, alpha {:.1f}",
                 doc.source, element.id, delta_e, alpha);
    return std::nullopt;
  }
  return image;
}

// Alpha-weighted mean colour of a layer (what a gradient looks like on average).
std::optional<Rgb> MeanColor(const Layer& layer) {
  double sum[3] = {0, 0, 0}, weight = 0;
  for (int y = 0; y < layer.rgba.rows; ++y) {
    const cv::Vec4b* row = layer.rgba.ptr<cv::Vec4b>(y);
    for (int x = 0; x < layer.rgba.cols; ++x) {
      const double a = row[x][3];
      for (int c = 0; c < 3; ++c) sum[c] += a * row[x][c];
      weight += a;
    }
  }
  if (weight <= 0) return std::nullopt;
  return Rgb{static_cast<uint8_t>(std::lround(sum[0] / weight)), static_cast<uint8_t>(std::lround(sum[1] / weight)),
             static_cast<uint8_t>(std::lround(sum[2] / weight))};
}

std::string PaintKindName(Paint::Kind kind) {
  switch (kind) {
    case Paint::Kind::kNone: return "none";
    case Paint::Kind::kColor: return "color";
    case Paint::Kind::kGradient: return "gradient";
    case Paint::Kind::kUnresolved: return "unresolved";
  }
  return "?";
}

}  // namespace

void InputOptions::Check() const {
  CheckOption(size >= 16 && size <= 4096, "--size", "must be between 16 and 4096 pixels");
  load.Check();
}

int64_t Drawing::ForegroundPixels() const {
  cv::Mat alpha;
  cv::extractChannel(raster, alpha, 3);
  return cv::countNonZero(alpha);
}

cv::Mat ComputePartMap(const std::vector<Layer>& layers, const cv::Mat& raster, const std::vector<uint8_t>& fades) {
  const int rows = raster.rows, cols = raster.cols;
  CheckInvariant(layers.size() < 65535, "too many parts for a 16-bit part map");
  cv::Mat best(rows, cols, CV_32F, cv::Scalar(0.f));
  cv::Mat transmittance(rows, cols, CV_32F, cv::Scalar(1.f));
  cv::Mat labels(rows, cols, CV_16U, cv::Scalar(0));
  // Front to back: contribution_i = alpha_i * prod_{j>i}(1 - alpha_j). Strict '>' keeps the
  // front-most part on ties. Rows are independent, so they are done in parallel, each pixel
  // still seeing the layers in the same order.
  tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& band) {
    for (int i = static_cast<int>(layers.size()) - 1; i >= 0; --i) {
      const Layer& layer = layers[i];
      const bool whole = size_t(i) < fades.size() && fades[size_t(i)];
      const int y0 = std::max(band.begin(), layer.roi.y), y1 = std::min(band.end(), layer.roi.y + layer.roi.height);
      for (int y = y0; y < y1; ++y) {
        const cv::Vec4b* src = layer.rgba.ptr<cv::Vec4b>(y - layer.roi.y);
        float* b = best.ptr<float>(y) + layer.roi.x;
        float* t = transmittance.ptr<float>(y) + layer.roi.x;
        uint16_t* l = labels.ptr<uint16_t>(y) + layer.roi.x;
        for (int x = 0; x < layer.roi.width; ++x) {
          const float a = src[x][3] / 255.f;
          if (a <= 0.f) continue;
          const float c = (whole ? 1.f : a) * t[x];
          if (c > b[x]) {
            b[x] = c;
            l[x] = static_cast<uint16_t>(i + 1);
          }
          t[x] *= 1.f - a;
        }
      }
    }
  });
  // Agree with the document raster on what is foreground.
  cv::Mat alpha;
  cv::extractChannel(raster, alpha, 3);
  labels.setTo(0, alpha == 0);
  cv::Mat unlabeled = (alpha > 0) & (labels == 0);
  if (cv::countNonZero(unlabeled) > 0 && cv::countNonZero(labels) > 0) {
    // Foreground no single layer explains (filters, group effects): nearest labelled pixel.
    cv::Mat source = labels == 0, distance, nearest;
    cv::distanceTransform(source, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<uint16_t> label_of_index(1, 0);
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        if (labels.at<uint16_t>(y, x) != 0) label_of_index.push_back(labels.at<uint16_t>(y, x));
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (!unlabeled.at<uint8_t>(y, x)) continue;
        const int idx = nearest.at<int>(y, x);
        if (idx > 0 && idx < static_cast<int>(label_of_index.size())) labels.at<uint16_t>(y, x) = label_of_index[idx];
      }
    }
  }
  return labels;
}

namespace {

// Whether the element or an ancestor (markers are inherited) names a marker, as an attribute or
// in its style attribute.
bool DrawsMarkers(pugi::xml_node node) {
  for (; node && node.type() == pugi::node_element; node = node.parent()) {
    for (const char* name : {"marker-start", "marker-mid", "marker-end", "marker"}) {
      const std::string_view value = node.attribute(name).value();
      if (!value.empty() && value != "none") return true;
    }
    if (std::string_view(node.attribute("style").value()).find("marker") != std::string_view::npos) return true;
  }
  return false;
}

}  // namespace

Drawing BuildDrawing(Document doc, const InputOptions& options) {
  options.Check();
  Drawing drawing;
  const std::vector<DrawableElement> drawables = doc.Drawables(options.parts);
  SvgRenderer renderer(doc, options.size);
  drawing.canvas = renderer.transform();
  drawing.raster = renderer.RenderDocument();

  std::vector<Layer> layers = RenderLayers(doc, renderer, drawables, options.max_layer_bytes);
  // A <style> sheet with rules: its selectors are rendered by librsvg but not resolved here.
  bool style_sheet = false;
  for (const pugi::xpath_node& node : doc.xml().select_nodes("//*[local-name()='style']"))
    style_sheet |= std::string_view(node.node().child_value()).find('{') != std::string_view::npos;
  for (size_t i = 0; i < drawables.size(); ++i) {
    const DrawableElement& element = drawables[i];
    Layer& layer = layers[i];
    if (layer.roi.area() == 0) continue;  // paints nothing anywhere (empty, clipped away, ...)
    Part part;
    part.id = element.id;
    part.name = element.name.empty() ? element.id : element.name;
    part.tag = element.tag;
    part.paint_order = static_cast<int>(drawing.parts.size());
    part.label = part.paint_order + 1;
    const ComputedStyle style = ResolveStyle(doc, element.node);
    part.markers = DrawsMarkers(element.node);
    part.fill = style.fill;
    part.opacity = style.opacity * style.fill_opacity * (style.fill.kind == Paint::Kind::kColor ? style.fill.alpha : 1.0);
    if (style.stroke.kind == Paint::Kind::kColor && style.stroke_width > 0) {
      part.stroke = style.stroke.color;
      part.stroke_width = style.stroke_width;
      part.stroke_opacity = style.opacity * style.stroke_opacity;
      part.stroke_linecap = style.stroke_linecap;
      part.stroke_linejoin = style.stroke_linejoin;
    }
    const std::optional<Rgb> measured = MeanColor(layer);
    if (style_sheet && measured) {  // the attributes may not be what is drawn
      part.color = *measured;
      part.color_measured = true;
    } else if (style.fill.kind == Paint::Kind::kColor) {
      part.color = style.fill.color;
    } else if (style.fill.kind == Paint::Kind::kNone && part.stroke) {
      part.color = *part.stroke;
      part.opacity = style.opacity * style.stroke_opacity;
    } else {
      part.color = measured.value_or(Rgb{0, 0, 0});
    }
    if (part.fill.kind == Paint::Kind::kGradient) part.gradient = CheckedGradient(doc, element, style.fill, renderer, part.opacity, layer);
    if (part.tag == "image") part.image = CheckedImage(doc, element, renderer, style.opacity, layer);
    part.bbox = layer.roi;
    cv::Mat alpha;
    cv::extractChannel(layer.rgba, alpha, 3);
    part.coverage_area = cv::countNonZero(alpha);
    double peak = 0;
    cv::minMaxLoc(alpha, nullptr, &peak);
    part.peak_alpha = peak / 255.0;
    part.fades = part.gradient && std::any_of(part.gradient->stops.begin(), part.gradient->stops.end(),
                                              [](const GradientGeometry::Stop& s) { return s.alpha < 0.999; });
    drawing.parts.push_back(std::move(part));
    drawing.layers.push_back(std::move(layer));
  }

  FinishDrawing(drawing);
  drawing.doc = std::move(doc);
  return drawing;
}

double SeeThroughOpacity(const Part& part) {
  return part.tag == "image" ? std::min(part.opacity, part.peak_alpha) : part.opacity;
}

bool IsSeeThrough(const Part& part) { return part.fades || SeeThroughOpacity(part) < kSeeThroughOpacity; }

double DrawnAlpha(const Part& part) { return part.fades ? 1.0 : std::max(1.0, part.peak_alpha * 255.0 * 0.5); }

void FinishDrawing(Drawing& drawing) {
  std::vector<uint8_t> fades;
  for (const Part& part : drawing.parts) fades.push_back(part.fades);
  drawing.part_map = ComputePartMap(drawing.layers, drawing.raster, fades);
  std::vector<int64_t> counts(drawing.parts.size() + 1, 0);
  for (int y = 0; y < drawing.part_map.rows; ++y) {
    const uint16_t* row = drawing.part_map.ptr<uint16_t>(y);
    for (int x = 0; x < drawing.part_map.cols; ++x) counts[row[x]]++;
  }
  for (Part& part : drawing.parts) part.visible_area = counts[part.label];

  drawing.palette.clear();
  // Palette: distinct fill colours weighted by visible area; a gradient adds its stops.
  std::map<Rgb, double> weights;
  for (const Part& part : drawing.parts) {
    if (part.visible_area == 0) continue;
    if (part.fill.kind == Paint::Kind::kGradient) {
      for (const Rgb& stop : part.fill.stops) weights[stop] += double(part.visible_area) / part.fill.stops.size();
    } else {
      weights[part.color] += part.visible_area;
    }
  }
  for (const auto& [color, weight] : weights) drawing.palette.push_back({color, weight});
  std::stable_sort(drawing.palette.begin(), drawing.palette.end(),
                   [](const PaletteEntry& a, const PaletteEntry& b) { return a.weight > b.weight; });
}

Drawing LoadDrawing(const std::filesystem::path& path, const InputOptions& options) {
  options.Check();
  return BuildDrawing(LoadSvgFile(path, options.load), options);
}

nlohmann::json PartsToJson(const Drawing& drawing) {
  nlohmann::json parts = nlohmann::json::array();
  for (const Part& p : drawing.parts) {
    nlohmann::json j = {{"label", p.label},
                        {"id", p.id},
                        {"name", p.name},
                        {"tag", p.tag},
                        {"paint_order", p.paint_order},
                        {"fill_kind", PaintKindName(p.fill.kind)},
                        {"color", ToHex(p.color)},
                        {"opacity", p.opacity},
                        {"visible_area", p.visible_area},
                        {"coverage_area", p.coverage_area},
                        {"bbox", {p.bbox.x, p.bbox.y, p.bbox.width, p.bbox.height}}};
    if (p.fill.kind == Paint::Kind::kGradient) {
      nlohmann::json stops = nlohmann::json::array();
      for (const Rgb& s : p.fill.stops) stops.push_back(ToHex(s));
      j["gradient"] = {{"id", p.fill.gradient_id}, {"stops", stops}};
      // Drawn in the views as a gradient (linear or radial) or as bands of flat colour.
      j["gradient"]["drawn_as"] = !p.gradient ? "bands"
                                  : p.gradient->type == GradientGeometry::Type::kRadial ? "radial"
                                                                                       : "linear";
    }
    if (p.stroke) {
      j["stroke"] = ToHex(*p.stroke);
      j["stroke_width"] = p.stroke_width;
    }
    parts.push_back(std::move(j));
  }
  return parts;
}

nlohmann::json PaletteToJson(const Drawing& drawing) {
  nlohmann::json palette = nlohmann::json::array();
  for (const PaletteEntry& e : drawing.palette) palette.push_back({{"color", ToHex(e.color)}, {"weight", e.weight}});
  return palette;
}

void WriteInputDebug(const Drawing& drawing, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  WritePng(dir / "raster.png", drawing.raster);
  WritePng(dir / "partmap.png", ColorizeLabels(drawing.part_map));
  nlohmann::json j = {{"parts", PartsToJson(drawing)}, {"palette", PaletteToJson(drawing)}};
  std::ofstream(dir / "parts.json") << j.dump(2) << "\n";
}

}  // namespace svg360
