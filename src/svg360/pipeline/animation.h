// Animated turntables for sharing (issue 39 §2): the views of one pitch ring as a looping GIF
// (giflib) or WebP (libwebp's animation encoder), for chat, issue trackers and docs.
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "svg360/color/color.h"
#include "svg360/pipeline/sprites.h"

namespace svg360 {

struct AnimationOptions {
  // Frames per second (default 12). GIF stores delays in hundredths of a second, so its delay
  // is round(100 / fps) of them; WebP's is round(1000 / fps) ms.
  double fps = 12;
  // Composited over this colour, opaque; none (default) = a transparent background.
  std::optional<Rgb> background;
  void Check() const;
};

// One GIF frame: indices into `palette` (at most 256 colours), `transparent` the index of the
// transparent colour or -1. With a transparent background a pixel is transparent below alpha
// 128 (GIF has one bit of alpha) and otherwise its straight colour; with a background, every
// pixel is composited over it. A frame of at most 256 distinct colours (255 with transparency)
// keeps them exactly; more are mapped to the 255 (256) most frequent ones by nearest RGB, without
// dithering.
struct GifFrame {
  std::vector<Rgb> palette;
  int transparent = -1;
  cv::Mat indices;  // CV_8U
  bool exact = true;
};
GifFrame QuantizeGifFrame(const cv::Mat& rgba, const std::optional<Rgb>& background);

// The frames as a looping animated GIF / lossless animated WebP, written atomically. Every frame
// must have the first one's size. InputError for an empty list or a file that cannot be written.
void WriteAnimatedGif(const std::filesystem::path& path, const std::vector<SpriteFrame>& frames,
                      const AnimationOptions& options);
void WriteAnimatedWebp(const std::filesystem::path& path, const std::vector<SpriteFrame>& frames,
                       const AnimationOptions& options);

}  // namespace svg360
