// Outputs for people: the self-contained turntable page (index.html, from viewer/index.html
// with the family embedded, so it works from file:// without a server) and turntable.svg
// (an animated SVG that cycles the pitch-0 ring with SMIL).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace svg360 {

// `views[i]` is the SVG text of manifest["views"][i]; `input_png` the bytes of input.png.
std::string ViewerHtml(const nlohmann::json& manifest, const std::vector<std::string>& views,
                       const std::vector<uint8_t>& input_png);

// One SVG whose frames are the given view SVGs, each shown for `seconds_per_frame` in turn.
// Part groups become classes (part-ID) so ids stay unique; attributes stay explicit. The canvas
// (viewBox, width, height) is the frames' own, which all views of a family share.
std::string TurntableSvg(const std::vector<std::string>& frames, double seconds_per_frame = 0.15);

std::string Base64(const std::vector<uint8_t>& bytes);

// Writes index.html and turntable.svg (the pitch-0 ring) into `folder`, which must hold
// input.png; `views[i]` is the SVG text of manifest["views"][i].
void WriteFamilyPages(const std::filesystem::path& folder, const nlohmann::json& manifest,
                      const std::vector<std::string>& views);

}  // namespace svg360
