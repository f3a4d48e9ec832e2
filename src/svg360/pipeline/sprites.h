// Sprite sheets for game engines (issue 17 §4): the views of one pitch ring packed into one PNG
// atlas plus a TexturePacker "JSON (Hash)" data file, the layout Phaser, PixiJS and Godot's
// TexturePacker importers read: `frames` by name with `frame` (where it lies in the atlas),
// `rotated`, `trimmed`, `spriteSourceSize` (where the trimmed box lies in the view) and
// `sourceSize` (the view), and `meta` with `image`, `format`, `size` and `scale`.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "svg360/render/view_render.h"

namespace svg360 {

struct SpriteFrame {
  std::string name;
  cv::Mat rgba;  // CV_8UC4 straight RGBA
};

struct SpriteSheet {
  cv::Mat atlas;        // CV_8UC4 straight RGBA, transparent between frames
  nlohmann::json data;  // the JSON-hash document
};

// Trims every frame to its non-transparent box (so engines draw it at spriteSourceSize within
// sourceSize and the turntable stays registered), then packs the boxes in the given order into
// rows of a near-square atlas, `padding` pixels apart (no bleeding under filtering).
// `image_name` is written as meta.image; `animation` names the frame sequence in `animations`
// (PixiJS reads it).
SpriteSheet PackSpriteSheet(const std::vector<SpriteFrame>& frames, const std::string& image_name,
                            const std::string& animation, int padding = 2);

// "yaw000", "yaw015", "yaw352.5": a ring frame's name from its yaw (taken modulo 360).
std::string SpriteName(double yaw);

// The indices of the views whose pitch is `pitch`, ordered by yaw modulo 360. Throws InputError
// naming `flag` (the option that chose the pitch) when the grid has no view at that pitch.
std::vector<size_t> RingViews(const std::vector<ViewAngle>& views, double pitch, const std::string& flag);

// The renders of RingViews(their angles, pitch, flag), as frames.
std::vector<SpriteFrame> RingFrames(const std::vector<ViewRender>& renders, double pitch, const std::string& flag);

// Writes `png` and the same path with ".json" (each atomically). `png` must end in ".png".
void WriteSpriteSheet(const std::filesystem::path& png, const SpriteSheet& sheet);

}  // namespace svg360
