// Lottie (Bodymovin JSON) turntables (issue 39 §1): the views of one pitch ring as one animation,
// a frame per view, each view's parts as named shape layers with their fills, strokes and paths,
// for the players app developers use (lottie-web, lottie-android, lottie-ios, rlottie) and the
// editors animators open Lottie files in.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "svg360/svg/drawing.h"
#include "svg360/vectorize/vectorize.h"

namespace svg360 {

struct LottieOptions {
  // Frames per second (default 12): the composition's `fr`; every view lasts one frame.
  double fps = 12;
  void Check() const;
};

// The animation: composition `w` x `h` = the views' raster side in pixels (every view must have
// the first one's size), `op` = the number of views, `nm` = `name`. Frame k shows views[k]: one
// shape layer per visible part (`nm` the part's name as in the view SVGs, `cl` its element id),
// in front-to-back layer order, shown for [k, k + 1). A layer holds one group per colour layer
// (its subpaths as `sh` shapes, an even-odd `fl` fill with the part's opacity) and one per stroke
// (`st` with width, caps and joins), top first. Coordinates are the view's pixels, rounded to
// 1/1000 px. Throws InputError for an empty list.
nlohmann::ordered_json LottieAnimation(const std::vector<const VectorView*>& views, const std::vector<Part>& parts,
                               const std::string& name, const LottieOptions& options);

// `animation` as compact JSON with a final newline, written atomically. `path` must end in .json.
void WriteLottie(const std::filesystem::path& path, const nlohmann::ordered_json& animation);

}  // namespace svg360
