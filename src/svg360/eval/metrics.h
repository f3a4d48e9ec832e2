// The paper's family metrics (SVG360 §4) computed on an output folder, without neural networks:
// path-count consistency (RMSE_path), colour-count and colour drift between adjacent views,
// front-view fidelity against the input, silhouette/SSIM continuity and part consistency.
// DINOv2 and DreamSim scores need model weights that cannot be downloaded here; they are left
// out rather than replaced by look-alikes under their names.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace svg360 {

// Reads OUT/manifest.json, the view SVGs and OUT/reference.png; renders every view with librsvg.
// Throws InputError when the folder is not an svg360 output.
nlohmann::json EvaluateFamily(const std::filesystem::path& folder);

// The input's canvas in a family's view rasters (manifest frame.input_rect, rounded and
// clipped to `raster`), or the whole raster for manifests without it.
cv::Rect InputCanvasPixels(const nlohmann::json& manifest, cv::Size raster);

// Adjacent view pairs of a grid: yaw neighbours on each pitch ring (wrapping around) and pitch
// neighbours at the same yaw. Pairs of indices into `views` (yaw, pitch in degrees).
std::vector<std::pair<int, int>> AdjacentViews(const std::vector<std::pair<double, double>>& views);

}  // namespace svg360
