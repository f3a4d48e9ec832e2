#include "svg360/pipeline/animation.h"

#include <gif_lib.h>
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/testing.h"

namespace fs = std::filesystem;

namespace svg360 {
namespace {

// A frame: left half red, right half blue, a transparent border of `border` pixels.
cv::Mat TwoColourFrame(int size, int border) {
  cv::Mat rgba(size, size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba(cv::Rect(border, border, size / 2 - border, size - 2 * border)).setTo(cv::Scalar(220, 30, 30, 255));
  rgba(cv::Rect(size / 2, border, size / 2 - border, size - 2 * border)).setTo(cv::Scalar(30, 30, 220, 255));
  return rgba;
}

TEST(Animation, AFewColoursKeepAnExactPaletteAndTransparency) {
  const cv::Mat rgba = TwoColourFrame(32, 4);
  const GifFrame frame = QuantizeGifFrame(rgba, std::nullopt);
  EXPECT_TRUE(frame.exact);
  ASSERT_EQ(frame.palette.size(), 3u);  // red, blue, the transparent slot
  EXPECT_EQ(frame.transparent, 2);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      const int i = frame.indices.at<uint8_t>(y, x);
      if (p[3] < 128) {
        EXPECT_EQ(i, frame.transparent);
        continue;
      }
      EXPECT_EQ(frame.palette[i], (Rgb{p[0], p[1], p[2]}));
    }
  // Over a background every pixel is opaque: no transparent slot.
  const GifFrame over = QuantizeGifFrame(rgba, Rgb{255, 255, 255});
  EXPECT_EQ(over.transparent, -1);
  EXPECT_EQ(over.palette.size(), 3u);  // red, blue, white
}

TEST(Animation, MoreThan256ColoursMapToTheNearestFrequentOnes) {
  cv::Mat rgba(20, 20, CV_8UC4);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) rgba.at<cv::Vec4b>(y, x) = cv::Vec4b(uint8_t(x * 12), uint8_t(y * 12), 100, 255);
  rgba(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(10, 200, 10, 255));  // the most frequent colour
  const GifFrame frame = QuantizeGifFrame(rgba, std::nullopt);
  EXPECT_FALSE(frame.exact);
  EXPECT_EQ(frame.palette.size(), 256u);
  EXPECT_EQ(frame.palette[0], (Rgb{10, 200, 10}));
  // Every pixel takes the palette colour nearest to its own (itself where it was kept).
  const auto distance = [](const cv::Vec4b& p, const Rgb& q) {
    return (p[0] - q.r) * (p[0] - q.r) + (p[1] - q.g) * (p[1] - q.g) + (p[2] - q.b) * (p[2] - q.b);
  };
  int kept = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      const int chosen = distance(p, frame.palette[frame.indices.at<uint8_t>(y, x)]);
      int best = std::numeric_limits<int>::max();
      for (const Rgb& q : frame.palette) best = std::min(best, distance(p, q));
      EXPECT_EQ(chosen, best) << x << "," << y;
      kept += chosen == 0;
    }
  EXPECT_GE(kept, 400 - (301 - 256));  // only the colours beyond the 256 most frequent move
}

// The GIF as giflib reads it back: frame count, delays, the loop extension, and every frame's
// pixels as the views' (the independent reader, Pillow, checks real families in
// tests/animation_test.sh). The same frames give the same bytes.
TEST(Animation, TheGifLoopsWithItsDelaysAndFrames) {
  const fs::path dir = testing::TempDir("animation");
  std::vector<SpriteFrame> frames;
  for (int k = 0; k < 3; ++k) frames.push_back({"yaw" + std::to_string(k), TwoColourFrame(24, 2 + k)});
  AnimationOptions options;
  options.fps = 10;
  WriteAnimatedGif(dir / "a.gif", frames, options);
  WriteAnimatedGif(dir / "b.gif", frames, options);
  EXPECT_EQ(ReadFileLimited(dir / "a.gif", 1 << 20), ReadFileLimited(dir / "b.gif", 1 << 20));
  int error = 0;
  GifFileType* gif = DGifOpenFileName((dir / "a.gif").c_str(), &error);
  ASSERT_NE(gif, nullptr);
  ASSERT_EQ(DGifSlurp(gif), GIF_OK);
  ASSERT_EQ(gif->ImageCount, 3);
  // giflib files the extensions before the first image with that image.
  bool loops = false;
  const SavedImage& first = gif->SavedImages[0];
  for (int e = 0; e < first.ExtensionBlockCount; ++e)
    if (first.ExtensionBlocks[e].Function == APPLICATION_EXT_FUNC_CODE && first.ExtensionBlocks[e].ByteCount == 11 &&
        std::memcmp(first.ExtensionBlocks[e].Bytes, "NETSCAPE2.0", 11) == 0)
      loops = true;
  EXPECT_TRUE(loops);
  for (int k = 0; k < 3; ++k) {
    GraphicsControlBlock control;
    ASSERT_EQ(DGifSavedExtensionToGCB(gif, k, &control), GIF_OK);
    EXPECT_EQ(control.DelayTime, 10);  // hundredths of a second at 10 fps
    const SavedImage& image = gif->SavedImages[k];
    const ColorMapObject* map = image.ImageDesc.ColorMap;
    ASSERT_NE(map, nullptr);
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) {
        const int i = image.RasterBits[y * 24 + x];
        const cv::Vec4b p = frames[k].rgba.at<cv::Vec4b>(y, x);
        if (p[3] < 128) {
          EXPECT_EQ(i, control.TransparentColor);
          continue;
        }
        EXPECT_EQ(map->Colors[i].Red, p[0]);
        EXPECT_EQ(map->Colors[i].Blue, p[2]);
      }
  }
  DGifCloseFile(gif, &error);
}

TEST(Animation, BadRequestsAreRefused) {
  const fs::path dir = testing::TempDir("animation_bad");
  EXPECT_THROW(WriteAnimatedGif(dir / "x.gif", {}, AnimationOptions{}), InputError);
  AnimationOptions fast;
  fast.fps = 0;
  EXPECT_THROW(fast.Check(), InputError);
}

}  // namespace
}  // namespace svg360
