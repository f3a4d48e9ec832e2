// libFuzzer target: the --grid parser. Any text either parses into at most max_views views,
// input view first, pitches within -90..90, or is refused with InputError.
#include <cmath>
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "svg360/camera/camera.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = (spdlog::set_level(spdlog::level::off), true);
  (void)quiet;
  const std::string spec(reinterpret_cast<const char*>(data), size);
  try {
    const auto views = svg360::ParseGrid(spec, 500);
    if (views.empty() || views.size() > 500) __builtin_trap();
    if (svg360::AngularDistanceDeg(views[0], {0, 0}) > 1e-6) __builtin_trap();
    for (const auto& v : views)
      if (!(v.pitch >= -90 && v.pitch <= 90) || !std::isfinite(v.yaw)) __builtin_trap();
  } catch (const svg360::InputError&) {
  }
  return 0;
}
