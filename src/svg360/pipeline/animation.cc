#include "svg360/pipeline/animation.h"

#include <gif_lib.h>
#include <webp/encode.h>
#include <webp/mux.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

namespace {

uint32_t PackRgb(const Rgb& c) { return uint32_t(c.r) << 16 | uint32_t(c.g) << 8 | c.b; }
Rgb UnpackRgb(uint32_t v) { return Rgb{uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)}; }

// The pixel as GIF shows it: its colour (composited over `background` when there is one), or
// nothing (transparent) when there is no background and alpha < 128.
std::optional<Rgb> GifPixel(const cv::Vec4b& p, const std::optional<Rgb>& background) {
  if (!background) {
    if (p[3] < 128) return std::nullopt;
    return Rgb{p[0], p[1], p[2]};
  }
  const auto over = [&](int c, int b) { return uint8_t((c * p[3] + b * (255 - p[3]) + 127) / 255); };
  return Rgb{over(p[0], background->r), over(p[1], background->g), over(p[2], background->b)};
}

void CheckFrames(const std::vector<SpriteFrame>& frames, const fs::path& path) {
  if (frames.empty()) throw InputError(path.string() + ": no frames to animate");
  for (const SpriteFrame& f : frames)
    CheckInvariant(f.rgba.type() == CV_8UC4 && f.rgba.size() == frames[0].rgba.size(),
                   "animation: every frame must be RGBA of the first frame's size");
}

// giflib writes through this: the file's bytes gathered in memory, then written atomically.
int AppendToString(GifFileType* gif, const GifByteType* bytes, int length) {
  static_cast<std::string*>(gif->UserData)->append(reinterpret_cast<const char*>(bytes), size_t(length));
  return length;
}

void ThrowIfGifFailed(int status, GifFileType* gif, const char* what) {
  if (status != GIF_ERROR) return;
  throw std::runtime_error(std::string("giflib: ") + what + ": " + GifErrorString(gif->Error));
}

// The application extension that makes browsers and viewers loop forever (NETSCAPE2.0, count 0).
void PutLoopForever(GifFileType* gif) {
  const GifByteType app[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  const GifByteType loop[] = {1, 0, 0};
  ThrowIfGifFailed(EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE), gif, "loop extension");
  ThrowIfGifFailed(EGifPutExtensionBlock(gif, sizeof app, app), gif, "loop extension");
  ThrowIfGifFailed(EGifPutExtensionBlock(gif, sizeof loop, loop), gif, "loop extension");
  ThrowIfGifFailed(EGifPutExtensionTrailer(gif), gif, "loop extension");
}

// One frame: its delay and transparency, its own colour table, its rows.
void PutGifFrame(GifFileType* gif, const GifFrame& frame, int delay_cs) {
  GraphicsControlBlock control{};
  control.DisposalMode = DISPOSE_BACKGROUND;  // each view replaces the last, transparency included
  control.UserInputFlag = false;
  control.DelayTime = delay_cs;
  control.TransparentColor = frame.transparent >= 0 ? frame.transparent : NO_TRANSPARENT_COLOR;
  GifByteType extension[4];
  EGifGCBToExtension(&control, extension);
  ThrowIfGifFailed(EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, sizeof extension, extension), gif, "frame control");
  int table = 2;
  while (table < int(frame.palette.size())) table *= 2;
  std::vector<GifColorType> colors(size_t(table), GifColorType{0, 0, 0});
  for (size_t i = 0; i < frame.palette.size(); ++i) colors[i] = {frame.palette[i].r, frame.palette[i].g, frame.palette[i].b};
  ColorMapObject* map = GifMakeMapObject(table, colors.data());
  if (!map) throw std::bad_alloc();
  const int status = EGifPutImageDesc(gif, 0, 0, frame.indices.cols, frame.indices.rows, false, map);
  GifFreeMapObject(map);
  ThrowIfGifFailed(status, gif, "frame");
  for (int y = 0; y < frame.indices.rows; ++y)
    ThrowIfGifFailed(EGifPutLine(gif, const_cast<GifPixelType*>(frame.indices.ptr<uint8_t>(y)), frame.indices.cols), gif,
                     "frame rows");
}

}  // namespace

void AnimationOptions::Check() const {
  CheckOption(fps > 0 && fps <= 100, "--animation-fps", "must be in (0, 100] frames per second");
}

GifFrame QuantizeGifFrame(const cv::Mat& rgba, const std::optional<Rgb>& background) {
  GifFrame out;
  std::map<uint32_t, int64_t> counts;
  bool any_transparent = false;
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const std::optional<Rgb> c = GifPixel(rgba.at<cv::Vec4b>(y, x), background);
      if (c) ++counts[PackRgb(*c)];
      else any_transparent = true;
    }
  const size_t room = any_transparent ? 255 : 256;
  // The most frequent colours first (ties by value, so the palette is the same every run).
  std::vector<std::pair<int64_t, uint32_t>> by_count;
  for (const auto& [packed, n] : counts) by_count.push_back({-n, packed});
  std::sort(by_count.begin(), by_count.end());
  out.exact = by_count.size() <= room;
  by_count.resize(std::min(by_count.size(), room));
  std::map<uint32_t, uint8_t> index;
  for (const auto& [n, packed] : by_count) {
    index[packed] = uint8_t(out.palette.size());
    out.palette.push_back(UnpackRgb(packed));
  }
  if (any_transparent) {
    out.transparent = int(out.palette.size());
    out.palette.push_back(Rgb{0, 0, 0});
  }
  const auto nearest = [&](uint32_t packed) {
    const Rgb c = UnpackRgb(packed);
    int best = 0, best_d = std::numeric_limits<int>::max();
    for (size_t i = 0; i < by_count.size(); ++i) {
      const Rgb& p = out.palette[i];
      const int d = (c.r - p.r) * (c.r - p.r) + (c.g - p.g) * (c.g - p.g) + (c.b - p.b) * (c.b - p.b);
      if (d < best_d) best_d = d, best = int(i);
    }
    return uint8_t(best);
  };
  out.indices.create(rgba.size(), CV_8U);
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const std::optional<Rgb> c = GifPixel(rgba.at<cv::Vec4b>(y, x), background);
      if (!c) {
        out.indices.at<uint8_t>(y, x) = uint8_t(out.transparent);
        continue;
      }
      const uint32_t packed = PackRgb(*c);
      auto found = index.find(packed);
      if (found == index.end()) found = index.emplace(packed, nearest(packed)).first;
      out.indices.at<uint8_t>(y, x) = found->second;
    }
  return out;
}

void WriteAnimatedGif(const fs::path& path, const std::vector<SpriteFrame>& frames, const AnimationOptions& options) {
  options.Check();
  CheckFrames(frames, path);
  std::string bytes;
  int error = 0;
  GifFileType* gif = EGifOpen(&bytes, AppendToString, &error);
  if (!gif) throw std::runtime_error(std::string("giflib: ") + GifErrorString(error));
  try {
    EGifSetGifVersion(gif, true);  // GIF89a: delays, transparency, the loop extension
    const cv::Size size = frames[0].rgba.size();
    ThrowIfGifFailed(EGifPutScreenDesc(gif, size.width, size.height, 8, 0, nullptr), gif, "screen");
    PutLoopForever(gif);
    const int delay_cs = std::max(1, int(std::lround(100.0 / options.fps)));
    for (const SpriteFrame& f : frames) PutGifFrame(gif, QuantizeGifFrame(f.rgba, options.background), delay_cs);
  } catch (...) {
    EGifCloseFile(gif, &error);
    throw;
  }
  if (EGifCloseFile(gif, &error) == GIF_ERROR) throw std::runtime_error(std::string("giflib: ") + GifErrorString(error));
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  WriteFileAtomic(path, bytes);
}

void WriteAnimatedWebp(const fs::path& path, const std::vector<SpriteFrame>& frames, const AnimationOptions& options) {
  options.Check();
  CheckFrames(frames, path);
  const cv::Size size = frames[0].rgba.size();
  WebPAnimEncoderOptions encoder_options;
  if (!WebPAnimEncoderOptionsInit(&encoder_options)) throw std::runtime_error("libwebp: version mismatch");
  encoder_options.anim_params.loop_count = 0;  // forever
  // The canvas colour players show: the background, else transparent (ARGB).
  const Rgb bg = options.background.value_or(Rgb{0, 0, 0});
  encoder_options.anim_params.bgcolor =
      options.background ? (0xffu << 24 | uint32_t(bg.r) << 16 | uint32_t(bg.g) << 8 | bg.b) : 0u;
  encoder_options.allow_mixed = 0;
  WebPAnimEncoder* encoder = WebPAnimEncoderNew(size.width, size.height, &encoder_options);
  if (!encoder) throw std::bad_alloc();
  WebPConfig config;
  if (!WebPConfigInit(&config)) throw std::runtime_error("libwebp: version mismatch");
  config.lossless = 1;
  config.exact = 1;  // keep the colours under transparent pixels as they are
  const int delay_ms = std::max(1, int(std::lround(1000.0 / options.fps)));
  int timestamp = 0;
  bool ok = true;
  for (const SpriteFrame& f : frames) {
    cv::Mat rgba = f.rgba;
    if (options.background) {
      rgba = f.rgba.clone();
      for (int y = 0; y < rgba.rows; ++y)
        for (int x = 0; x < rgba.cols; ++x) {
          cv::Vec4b& p = rgba.at<cv::Vec4b>(y, x);
          const Rgb c = *GifPixel(p, options.background);
          p = cv::Vec4b(c.r, c.g, c.b, 255);
        }
    }
    WebPPicture picture;
    WebPPictureInit(&picture);
    picture.use_argb = 1;
    picture.width = size.width;
    picture.height = size.height;
    ok = ok && WebPPictureImportRGBA(&picture, rgba.ptr<uint8_t>(), int(rgba.step)) &&
         WebPAnimEncoderAdd(encoder, &picture, timestamp, &config);
    WebPPictureFree(&picture);
    timestamp += delay_ms;
  }
  WebPData data;
  WebPDataInit(&data);
  ok = ok && WebPAnimEncoderAdd(encoder, nullptr, timestamp, nullptr) && WebPAnimEncoderAssemble(encoder, &data);
  const std::string message = ok ? "" : std::string("libwebp: ") + WebPAnimEncoderGetError(encoder);
  WebPAnimEncoderDelete(encoder);
  if (!ok) {
    WebPDataClear(&data);
    throw std::runtime_error(message);
  }
  const std::string bytes(reinterpret_cast<const char*>(data.bytes), data.size);
  WebPDataClear(&data);
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  WriteFileAtomic(path, bytes);
}

}  // namespace svg360
