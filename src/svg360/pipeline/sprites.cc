#include "svg360/pipeline/sprites.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

// The frame's non-transparent box; a fully transparent frame keeps one pixel so every frame
// has a region engines can draw.
cv::Rect OpaqueBox(const cv::Mat& rgba) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  const cv::Rect box = cv::boundingRect(alpha);
  return box.area() > 0 ? box : cv::Rect(0, 0, 1, 1);
}

// Row ("shelf") packing in order: boxes go left to right until the row would pass `width`.
std::vector<cv::Point> ShelfPositions(const std::vector<cv::Size>& sizes, int width, int padding, cv::Size* atlas) {
  std::vector<cv::Point> at;
  int x = 0, y = 0, row_height = 0, used_width = 0;
  for (const cv::Size& s : sizes) {
    if (x > 0 && x + s.width > width) {
      x = 0;
      y += row_height + padding;
      row_height = 0;
    }
    at.push_back({x, y});
    used_width = std::max(used_width, x + s.width);
    row_height = std::max(row_height, s.height);
    x += s.width + padding;
  }
  *atlas = cv::Size(std::max(1, used_width), std::max(1, y + row_height));
  return at;
}

nlohmann::json Rect(const cv::Rect& r) { return {{"x", r.x}, {"y", r.y}, {"w", r.width}, {"h", r.height}}; }

}  // namespace

std::string SpriteName(double yaw) {
  double y = std::fmod(yaw, 360.0);
  if (y < 0) y += 360.0;
  char name[32];
  if (std::abs(y - std::round(y)) < 1e-6) std::snprintf(name, sizeof name, "yaw%03d", int(std::lround(y)) % 360);
  else std::snprintf(name, sizeof name, "yaw%05.1f", y);
  return name;
}

SpriteSheet PackSpriteSheet(const std::vector<SpriteFrame>& frames, const std::string& image_name,
                            const std::string& animation, int padding) {
  CheckInvariant(!frames.empty(), "PackSpriteSheet: no frames");
  std::vector<cv::Rect> boxes;
  std::vector<cv::Size> sizes;
  double area = 0;
  int widest = 0;
  for (const SpriteFrame& f : frames) {
    CheckInvariant(f.rgba.type() == CV_8UC4, "PackSpriteSheet: frames must be RGBA");
    boxes.push_back(OpaqueBox(f.rgba));
    sizes.push_back(boxes.back().size());
    area += double(boxes.back().width + padding) * (boxes.back().height + padding);
    widest = std::max(widest, boxes.back().width);
  }
  cv::Size atlas_size;
  const int width = std::max(widest, static_cast<int>(std::ceil(std::sqrt(area))));
  const std::vector<cv::Point> at = ShelfPositions(sizes, width, padding, &atlas_size);

  SpriteSheet sheet;
  sheet.atlas = cv::Mat::zeros(atlas_size, CV_8UC4);
  nlohmann::json named = nlohmann::json::object(), sequence = nlohmann::json::array();
  std::set<std::string> seen;
  for (size_t i = 0; i < frames.size(); ++i) {
    const SpriteFrame& f = frames[i];
    CheckInvariant(seen.insert(f.name).second, "PackSpriteSheet: two frames named " + f.name);
    const cv::Rect placed(at[i], sizes[i]);
    f.rgba(boxes[i]).copyTo(sheet.atlas(placed));
    named[f.name] = {{"frame", Rect(placed)},
                     {"rotated", false},
                     {"trimmed", boxes[i].size() != f.rgba.size()},
                     {"spriteSourceSize", Rect(boxes[i])},
                     {"sourceSize", {{"w", f.rgba.cols}, {"h", f.rgba.rows}}},
                     {"pivot", {{"x", 0.5}, {"y", 0.5}}}};
    sequence.push_back(f.name);
  }
  sheet.data = {{"frames", named},
                {"animations", {{animation, sequence}}},
                {"meta",
                 {{"app", "svg360"},
                  {"version", "1.0"},
                  {"image", image_name},
                  {"format", "RGBA8888"},
                  {"size", {{"w", atlas_size.width}, {"h", atlas_size.height}}},
                  {"scale", "1"}}}};
  return sheet;
}

std::vector<size_t> RingViews(const std::vector<ViewAngle>& views, double pitch, const std::string& flag) {
  std::vector<std::pair<double, size_t>> ring;
  std::set<double> pitches;
  for (size_t i = 0; i < views.size(); ++i) {
    pitches.insert(views[i].pitch);
    if (std::abs(views[i].pitch - pitch) > 1e-9) continue;
    double yaw = std::fmod(views[i].yaw, 360.0);
    ring.push_back({yaw < 0 ? yaw + 360.0 : yaw, i});
  }
  if (ring.empty()) {
    std::string list;
    for (double p : pitches) list += (list.empty() ? "" : ", ") + std::to_string(int(std::lround(p)));
    throw InputError(flag + " " + std::to_string(pitch) + ": the grid has no view at that pitch (it has " + list + ")");
  }
  std::sort(ring.begin(), ring.end());
  std::vector<size_t> indices;
  for (const auto& entry : ring) indices.push_back(entry.second);
  return indices;
}

std::vector<SpriteFrame> RingFrames(const std::vector<ViewRender>& renders, double pitch, const std::string& flag) {
  std::vector<ViewAngle> views;
  for (const ViewRender& render : renders) views.push_back(render.view);
  std::vector<SpriteFrame> frames;
  for (size_t i : RingViews(views, pitch, flag)) frames.push_back({SpriteName(renders[i].view.yaw), renders[i].rgba});
  return frames;
}

void WriteSpriteSheet(const fs::path& png, const SpriteSheet& sheet) {
  CheckOption(png.extension() == ".png", "--export-sprites", "must name a .png file");
  const std::vector<uint8_t> bytes = EncodePng(sheet.atlas);
  fs::path json = png;
  json.replace_extension(".json");
  if (!png.parent_path().empty()) fs::create_directories(png.parent_path());
  WriteFileAtomic(png, std::string(bytes.begin(), bytes.end()));
  WriteFileAtomic(json, sheet.data.dump(2) + "\n");
}

}  // namespace svg360
