#include "svg360/vectorize/trace.h"

#include <potracelib.h>

#include <algorithm>
#include <charconv>
#include <bit>
#include <cmath>
#include <cstring>
#include <string_view>
#include <cstdio>
#include <memory>

#include "svg360/util/error.h"

namespace svg360 {

void TraceOptions::Check() const {
  CheckOption(turdsize >= 0 && turdsize <= 10000, "--turdsize", "must be 0 to 10000");
  CheckOption(alphamax >= 0 && alphamax <= 1.3334, "--alphamax", "must be 0 to 1.3334");
  CheckOption(opttolerance >= 0 && opttolerance <= 10, "--opttolerance", "must be 0 to 10");
  CheckOption(precision >= 0 && precision <= 6, "--precision", "must be 0 to 6 decimals");
}

namespace {

// FormatNumber's digits appended to `out`; `scale` = 10^precision.
void AppendNumber(std::string& out, double value, int precision, double scale) {
  double rounded = std::round(value * scale) / scale;
  if (rounded == 0) rounded = 0;  // no "-0"
  // std::to_chars: the same correctly rounded digits as printf("%.*f"), without the locale and
  // format parsing (it was 4 % of a run on path-heavy drawings).
  char buffer[400];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, rounded, std::chars_format::fixed, precision);
  if (error != std::errc()) {  // not reached for finite doubles
    out += std::to_string(rounded);
    return;
  }
  std::string_view s(buffer, size_t(end - buffer));
  if (s.find('.') != std::string_view::npos) {
    while (!s.empty() && s.back() == '0') s.remove_suffix(1);
    if (!s.empty() && s.back() == '.') s.remove_suffix(1);
  }
  out += s;
}

}  // namespace

std::string FormatNumber(double value, int precision) {
  std::string out;
  AppendNumber(out, value, precision, std::pow(10.0, precision));
  return out;
}

int PathFrame::Decimals(int precision) const {
  const double pixels_per_unit = 1.0 / units_per_pixel;
  return std::clamp(precision + static_cast<int>(std::ceil(std::log10(pixels_per_unit) - 1e-9)), 0, 9);
}

namespace {

// Eight mask bytes as eight bits, the first byte in the top bit: each non-zero byte's top bit
// set (SWAR), then gathered into one byte by a multiply whose partial products never overlap.
inline uint8_t NonZeroBits(const uint8_t* bytes) {
  uint64_t v;
  std::memcpy(&v, bytes, sizeof v);  // little-endian: bytes[0] is the low byte
  constexpr uint64_t kLow7 = 0x7F7F7F7F7F7F7F7FULL, kHigh = 0x8080808080808080ULL;
  const uint64_t top = (((v & kLow7) + kLow7) | v) & kHigh;
  // Byte j's bit (at 8 j after the shift) lands at bit 63 - j: the product's top byte.
  return uint8_t(((top >> 7) * 0x8040201008040201ULL) >> 56);
}

}  // namespace

std::vector<Subpath> TraceMask(const cv::Mat& mask, cv::Point2d offset, const TraceOptions& options, double scale,
                               const PathFrame& frame) {
  CheckInvariant(mask.type() == CV_8UC1, "TraceMask expects CV_8UC1");
  std::vector<Subpath> out;
  if (mask.empty()) return out;
  constexpr int kBits = 8 * sizeof(potrace_word);
  const int w = mask.cols, h = mask.rows, dy = (w + kBits - 1) / kBits;
  std::vector<potrace_word> words(size_t(dy) * h, 0);
  potrace_word any = 0;
  for (int y = 0; y < h; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    potrace_word* line = words.data() + size_t(y) * dy;
    // One word at a time, leftmost pixel in the top bit (potrace's layout), eight pixels per
    // step where a whole word is in the row.
    for (int wi = 0; wi < dy; ++wi) {
      const int x0 = wi * kBits, x1 = std::min(w, x0 + kBits);
      potrace_word word = 0;
      int x = x0;
      if (std::endian::native == std::endian::little && x1 - x0 == kBits)
        for (; x < x1; x += 8) word = (word << 8) | potrace_word(NonZeroBits(row + x));
      for (; x < x1; ++x) word = (word << 1) | potrace_word(row[x] != 0);
      line[wi] = x1 - x0 == kBits ? word : word << (kBits - (x1 - x0));
      any |= word;
    }
  }
  if (!any) return out;
  potrace_bitmap_t bitmap{w, h, dy, words.data()};
  std::unique_ptr<potrace_param_t, decltype(&potrace_param_free)> param(potrace_param_default(), potrace_param_free);
  CheckInvariant(param != nullptr, "potrace_param_default failed");
  param->turdsize = static_cast<int>(std::lround(options.turdsize * scale * scale));
  param->alphamax = options.alphamax;
  param->opttolerance = options.opttolerance;
  param->opticurve = options.opttolerance > 0 ? 1 : 0;
  std::unique_ptr<potrace_state_t, decltype(&potrace_state_free)> state(potrace_trace(param.get(), &bitmap),
                                                                         potrace_state_free);
  CheckInvariant(state && state->status == POTRACE_STATUS_OK, "potrace_trace failed");
  const int p = frame.Decimals(options.precision);
  const double k = frame.units_per_pixel / scale;
  // Potrace's y runs along our rows, so coordinates map directly (orientation of outer
  // boundaries and holes is mirrored, which even-odd filling does not care about).
  const double decimal_scale = std::pow(10.0, p);
  // Appended in place: a temporary string per coordinate was most of this loop's cost.
  auto point = [&](std::string& d, char command, const potrace_dpoint_t& q) {
    if (command) d += command;
    AppendNumber(d, frame.origin_x + (q.x + offset.x) * k, p, decimal_scale);
    d += ' ';
    AppendNumber(d, frame.origin_y + (q.y + offset.y) * k, p, decimal_scale);
  };
  for (const potrace_path_t* path = state->plist; path; path = path->next) {
    const potrace_curve_t& curve = path->curve;
    if (curve.n == 0) continue;
    std::string d;
    point(d, 'M', curve.c[curve.n - 1][2]);
    for (int i = 0; i < curve.n; ++i) {
      if (curve.tag[i] == POTRACE_CURVETO) {
        point(d, 'C', curve.c[i][0]);
        d += ' ';
        point(d, 0, curve.c[i][1]);
        d += ' ';
        point(d, 0, curve.c[i][2]);
      } else {
        point(d, 'L', curve.c[i][1]);
        point(d, 'L', curve.c[i][2]);
      }
    }
    d += "Z";
    out.push_back({std::move(d), double(path->sign == '+' ? path->area : -path->area) / (scale * scale)});
  }
  return out;
}

}  // namespace svg360
