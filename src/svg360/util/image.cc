#include "svg360/util/image.h"

#include <png.h>

#include <bit>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "svg360/util/error.h"
#include "svg360/util/opencv_extra.h"
#include "svg360/util/output_dir.h"

namespace svg360 {

namespace {

// libpng's output callback: appends to the byte vector it was given.
void AppendPngBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* bytes = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
  try {
    bytes->insert(bytes->end(), data, data + length);
  } catch (const std::bad_alloc&) {
    png_error(png, "out of memory");  // no C++ exception may cross libpng's C frames
  }
}

void IgnorePngWarning(png_structp, png_const_charp) {}

int PngColorType(int channels) {
  switch (channels) {
    case 1: return PNG_COLOR_TYPE_GRAY;
    case 3: return PNG_COLOR_TYPE_RGB;
    default: return PNG_COLOR_TYPE_RGB_ALPHA;
  }
}

// The header and rows; false where libpng reported an error (its longjmp lands here, in a frame
// that holds no C++ object).
bool WritePngRows(png_structp png, png_infop info, const cv::Mat& image) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_IHDR(png, info, png_uint_32(image.cols), png_uint_32(image.rows), image.depth() == CV_16U ? 16 : 8,
               PngColorType(image.channels()), PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_compression_level(png, 3);
  png_write_info(png, info);
  if (image.depth() == CV_16U && std::endian::native == std::endian::little) png_set_swap(png);  // PNG is big-endian
  for (int y = 0; y < image.rows; ++y) png_write_row(png, image.ptr<png_byte>(y));
  png_write_end(png, info);
  return true;
}

}  // namespace

// Our own libpng encoder rather than cv::imencode: the "up" filter and zlib level 3 make the
// contact sheet 3.8x faster to encode than OpenCV's adaptive filters at level 6, and 3 % smaller
// (its flat thumbnails repeat row after row); single views grow by ~20 %. Deterministic: the
// same pixels give the same bytes.
std::vector<uint8_t> EncodePng(const cv::Mat& image) {
  const int depth = image.depth(), channels = image.channels();
  CheckInvariant((depth == CV_8U && (channels == 1 || channels == 3 || channels == 4)) || (depth == CV_16U && channels == 1),
                 "EncodePng: an 8-bit gray, RGB or RGBA image or a 16-bit gray one");
  std::vector<uint8_t> bytes;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, IgnorePngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  bool ok = info != nullptr;
  if (ok) {
    png_set_write_fn(png, &bytes, AppendPngBytes, nullptr);
    ok = WritePngRows(png, info, image);
  }
  png_destroy_write_struct(&png, &info);
  if (!ok) throw std::runtime_error("PNG encoder failed (" + std::to_string(image.cols) + " x " + std::to_string(image.rows) + ")");
  return bytes;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  const std::vector<uint8_t> bytes = EncodePng(image);
  WriteFile(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Mat ReadPngRgba(const std::filesystem::path& path) {
  cv::Mat image = ReadImageFile(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(path.string() + ": cannot read image");
  if (image.depth() != CV_8U) {
    image.convertTo(image, CV_8U, 1.0 / 257.0);
  }
  cv::Mat rgba;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, rgba, cv::COLOR_GRAY2RGBA); break;
    case 3: cv::cvtColor(image, rgba, cv::COLOR_BGR2RGBA); break;
    case 4: cv::cvtColor(image, rgba, cv::COLOR_BGRA2RGBA); break;
    default: throw InputError(path.string() + ": unsupported channel count");
  }
  return rgba;
}

cv::Vec3b LabelColor(int label) {
  if (label == 0) return {255, 255, 255};
  // Golden-ratio hue walk: neighbouring labels get clearly different colours.
  const double hue = std::fmod(label * 0.61803398875, 1.0) * 180.0;
  const double sat = 150 + (label * 37) % 100;
  const double val = 170 + (label * 53) % 80;
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, sat, val));
  cv::Mat rgb;
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  return rgb.at<cv::Vec3b>(0, 0);
}

cv::Mat ColorizeLabels(const cv::Mat& labels) {
  CheckInvariant(labels.type() == CV_16UC1, "ColorizeLabels expects CV_16UC1");
  cv::Mat out(labels.size(), CV_8UC3);
  std::vector<cv::Vec3b> cache;
  for (int y = 0; y < labels.rows; ++y) {
    const uint16_t* row = labels.ptr<uint16_t>(y);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const int l = row[x];
      if (l >= static_cast<int>(cache.size())) {
        for (int k = cache.size(); k <= l; ++k) cache.push_back(LabelColor(k));
      }
      dst[x] = cache[l];
    }
  }
  return out;
}

cv::Mat CompositeOver(const cv::Mat& rgba, cv::Vec3b background) {
  CheckInvariant(rgba.type() == CV_8UC4, "CompositeOver expects CV_8UC4");
  cv::Mat out(rgba.size(), CV_8UC3);
  for (int y = 0; y < rgba.rows; ++y) {
    const cv::Vec4b* src = rgba.ptr<cv::Vec4b>(y);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgba.cols; ++x) {
      const int a = src[x][3];
      for (int c = 0; c < 3; ++c) {
        dst[x][c] = static_cast<uint8_t>((src[x][c] * a + background[c] * (255 - a) + 127) / 255);
      }
    }
  }
  return out;
}

double MaskIou(const cv::Mat& a, const cv::Mat& b) {
  CheckInvariant(a.size() == b.size(), "MaskIou: size mismatch");
  cv::Mat ia = a != 0, ib = b != 0;
  const double inter = cv::countNonZero(ia & ib);
  const double uni = cv::countNonZero(ia | ib);
  return uni == 0 ? 1.0 : inter / uni;
}

double MaskAgreementWithin(const cv::Mat& a, const cv::Mat& b, int r) {
  CheckInvariant(a.size() == b.size(), "MaskAgreementWithin: size mismatch");
  const cv::Mat ia = a != 0, ib = b != 0;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1});
  cv::Mat grown_a, grown_b;
  cv::dilate(ia, grown_a, disc);
  cv::dilate(ib, grown_b, disc);
  const double total = cv::countNonZero(ia) + cv::countNonZero(ib);
  return total > 0 ? (cv::countNonZero(ia & grown_b) + cv::countNonZero(ib & grown_a)) / total : 1.0;
}

namespace {

// One axis of an area shrink: per output index, the source indices it overlaps (from
// first[o], count[o] of them) and their weights in fixed point, which sum to exactly
// 1 << kAreaBits per output (each weight is the difference of the rounded running sums).
constexpr int kAreaBits = 12;
struct AreaTaps {
  std::vector<int> first, count;
  std::vector<uint32_t> weight;  // per output, count[o] weights, concatenated
};

AreaTaps AreaAxis(int from, int to) {
  AreaTaps taps;
  const double scale = double(from) / double(to), one = double(1 << kAreaBits);
  for (int o = 0; o < to; ++o) {
    const double a = o * scale, b = std::min(double(from), (o + 1) * scale);
    const int first = int(a);
    taps.first.push_back(first);
    double covered = 0;
    int64_t given = 0;
    int i = first;
    for (; i < from && i < b; ++i) {
      covered += std::min(b, i + 1.0) - std::max(a, double(i));
      const int64_t running = std::llround(covered / (b - a) * one);
      taps.weight.push_back(uint32_t(running - given));
      given = running;
    }
    taps.count.push_back(i - first);
  }
  return taps;
}

// sums[x] += in[x] x weight: the shrink's larger pass. AVX2 where the CPU has it (SSE2 has no
// 32-bit multiply); integers, so the same sums either way.
__attribute__((target_clones("avx2", "default"))) void AddWeightedRow(const uint8_t* __restrict in, uint32_t weight,
                                                                      uint32_t* __restrict sums, int n) {
  for (int x = 0; x < n; ++x) sums[x] += uint32_t(in[x]) * weight;
}

// Output row by output row, averaged down (a weighted sum of whole source rows,
// AddWeightedRow: the larger pass), then across (a few taps per output pixel) for a fixed
// channel count. 32 bits hold every sum: at most 255 x 2^24 plus the rounding half 2^23.
template <int kChannels>
cv::Mat ShrinkWith(const cv::Mat& image, const AreaTaps& down, const AreaTaps& across) {
  static_assert(kAreaBits == 12, "the 32-bit sums need 2 x kAreaBits <= 24");
  const int rows = int(down.first.size()), columns = int(across.first.size());
  const int source_width = image.cols * kChannels;
  cv::Mat out(rows, columns, CV_8UC(kChannels));
  std::vector<uint32_t> column_sums(static_cast<size_t>(source_width));
  const uint32_t* w_down = down.weight.data();
  for (int o = 0; o < rows; ++o) {
    uint32_t* sums = column_sums.data();
    std::fill_n(sums, source_width, 0u);
    for (int k = 0; k < down.count[size_t(o)]; ++k, ++w_down)
      AddWeightedRow(image.ptr<uint8_t>(down.first[size_t(o)] + k), *w_down, sums, source_width);
    uint8_t* to = out.ptr<uint8_t>(o);
    const uint32_t* w = across.weight.data();
    for (int x = 0; x < columns; ++x) {
      uint32_t sum[kChannels] = {};
      const uint32_t* px = sums + size_t(across.first[size_t(x)]) * kChannels;
      for (int k = across.count[size_t(x)]; k > 0; --k, ++w, px += kChannels)
        for (int c = 0; c < kChannels; ++c) sum[c] += px[c] * *w;
      for (int c = 0; c < kChannels; ++c) to[x * kChannels + c] = uint8_t((sum[c] + (1u << (2 * kAreaBits - 1))) >> (2 * kAreaBits));
    }
  }
  return out;
}

}  // namespace

cv::Mat ShrinkByArea(const cv::Mat& image, cv::Size size) {
  CheckInvariant(image.depth() == CV_8U && image.channels() <= 4 && size.width > 0 && size.height > 0 &&
                     size.width <= image.cols && size.height <= image.rows,
                 "ShrinkByArea: an 8-bit image of up to four channels, no smaller than the output");
  const AreaTaps down = AreaAxis(image.rows, size.height), across = AreaAxis(image.cols, size.width);
  switch (image.channels()) {
    case 1: return ShrinkWith<1>(image, down, across);
    case 2: return ShrinkWith<2>(image, down, across);
    case 3: return ShrinkWith<3>(image, down, across);
    default: return ShrinkWith<4>(image, down, across);
  }
}

cv::Mat AlphaMask(const cv::Mat& rgba, int threshold) {
  CheckInvariant(rgba.type() == CV_8UC4, "AlphaMask expects CV_8UC4");
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  return alpha >= threshold;
}

double Ssim(const cv::Mat& rgba_a, const cv::Mat& rgba_b) {
  CheckInvariant(rgba_a.size() == rgba_b.size(), "Ssim: size mismatch");
  auto gray = [](const cv::Mat& rgba) {
    cv::Mat g, f;
    cv::cvtColor(CompositeOver(rgba, {255, 255, 255}), g, cv::COLOR_RGB2GRAY);
    g.convertTo(f, CV_64F);
    return f;
  };
  const cv::Mat x = gray(rgba_a), y = gray(rgba_b);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  auto blur = [](const cv::Mat& m) {
    cv::Mat out;
    cv::GaussianBlur(m, out, cv::Size(11, 11), 1.5);
    return out;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx), syy = blur(y.mul(y)) - my.mul(my), sxy = blur(x.mul(y)) - mx.mul(my);
  cv::Mat num = (2 * mx.mul(my) + c1).mul(2 * sxy + c2);
  cv::Mat den = (mx.mul(mx) + my.mul(my) + c1).mul(sxx + syy + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return cv::mean(map)[0];
}

cv::Mat NearestSourcePixel(const cv::Mat& sources) {
  cv::Mat nearest_of(sources.size(), CV_32SC2, cv::Scalar(-1, -1));
  if (cv::countNonZero(sources) == 0) return nearest_of;
  // distanceTransform labels the zero pixels of its input (here the sources) 1, 2, ... in scan order.
  cv::Mat distance, label;
  cv::distanceTransform(sources == 0, distance, label, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Vec2i> seeds(1, {-1, -1});
  for (int y = 0; y < sources.rows; ++y)
    for (int x = 0; x < sources.cols; ++x)
      if (sources.at<uint8_t>(y, x)) seeds.push_back({x, y});
  for (int y = 0; y < sources.rows; ++y)
    for (int x = 0; x < sources.cols; ++x) {
      const int k = label.at<int>(y, x);
      if (k > 0 && size_t(k) < seeds.size()) nearest_of.at<cv::Vec2i>(y, x) = seeds[size_t(k)];
    }
  return nearest_of;
}

}  // namespace svg360
