// libFuzzer target: SVG loading end to end at a small size — parse, sanitize, limits, stable ids,
// part extraction, librsvg rasterization of the document and of every element, part map.
// Any input must either load or be refused with InputError; nothing else may escape.
#include <spdlog/spdlog.h>

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "svg360/svg/drawing.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = (spdlog::set_level(spdlog::level::off), true);
  (void)quiet;
  svg360::InputOptions options;
  options.size = 32;
  options.load.max_elements = 2000;  // keep each execution short; the limits themselves are tested
  options.load.max_expanded_elements = 20000;
  try {
    svg360::Document doc = svg360::ParseSvg(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.svg",
                                            options.load);
    svg360::Drawing drawing = svg360::BuildDrawing(std::move(doc), options);
    int64_t visible = 0;
    for (const auto& part : drawing.parts) visible += part.visible_area;
    if (visible != drawing.ForegroundPixels()) __builtin_trap();  // the part map's invariant
  } catch (const svg360::InputError&) {
  }
  return 0;
}
