// Colours: sRGB <-> CIELAB through lcms2 and CIEDE2000 distances (lcms2's cmsCIE2000DeltaE).
// Used by the palette (svg), colour layers (vectorize) and palette alignment (refine, SVG360 §3.3).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace svg360 {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  auto operator<=>(const Rgb&) const = default;
};

// CIELAB (D50, as lcms2's Lab profile).
struct Lab {
  double L = 0, a = 0, b = 0;
};

// "#rrggbb" lower case.
std::string ToHex(Rgb color);

// sRGB (8-bit) to CIELAB D50 through an lcms2 transform. Thread-safe.
Lab ToLab(Rgb color);
// Converts many colours at once (much faster per colour than ToLab). Thread-safe.
std::vector<Lab> ToLab(const std::vector<Rgb>& colors);
// CIELAB D50 back to 8-bit sRGB (clipped). Thread-safe.
Rgb ToRgb(const Lab& lab);

// CIEDE2000 colour difference with kL = kC = kH = 1.
double DeltaE2000(const Lab& a, const Lab& b);
double DeltaE2000(Rgb a, Rgb b);
// The mean CIEDE2000 between a[i] and b[i] (0 for none), with one batch conversion each.
double MeanDeltaE2000(const std::vector<Rgb>& a, const std::vector<Rgb>& b);

// A parsed CSS colour: RGB plus alpha in [0, 1].
struct CssColor {
  Rgb rgb;
  double alpha = 1.0;
};

// Parses a CSS/SVG colour: #rgb, #rgba, #rrggbb, #rrggbbaa, rgb()/rgba() with numbers or
// percentages, and the 147 CSS named colours plus "transparent". Returns nullopt for anything
// else (including "none", "currentColor" and url(...), which the caller resolves).
std::optional<CssColor> ParseCssColor(std::string_view text);

}  // namespace svg360
