// The family's output files (internal to pipeline/): the per-view files as each view is done, then
// the exports, the manifest, the viewer page, the contact sheet, the input stage's files and
// options.json. RunPipeline calls them in that order.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "svg360/pipeline/pipeline.h"
#include "svg360/pipeline/view_canvas.h"
#include "svg360/vectorize/view_svg.h"

namespace svg360 {

// `j` as indented JSON with a final newline.
void WriteJson(const std::filesystem::path& path, const nlohmann::json& j);

// What every view wrote: its SVG text, caption and manifest entry.
struct ViewFiles {
  std::vector<std::string> svgs, captions;
  nlohmann::json manifest = nlohmann::json::array();
};

// The --export-* files beside the output folder: mesh, Gaussians, views folder, sprite sheet,
// animated GIF and WebP, Lottie (named after `input`'s file name).
void WriteExports(const StageResults& r, const std::filesystem::path& input, const OutputOptions& output);

// The folders the per-view files go into, made before the views stream in.
void MakeViewFolders(const std::filesystem::path& out, const RunOptions& options);

// One view, as soon as it is done (on a worker thread): views/STEM.svg, rasters/STEM.png
// (--keep-rasters) and the part-id dumps (--debug-dir). Returns the SVG text.
std::string WriteOneView(const std::filesystem::path& out, const StageResults& r, size_t i, const SvgSize& svg_size,
                         const RunOptions& options);

// Every view's caption and manifest entry, with the SVG texts the stream wrote.
ViewFiles ListViewFiles(const StageResults& r, const RunOptions& options, std::vector<std::string> svgs);

// The family's files besides the views (which the stream wrote): input and reference images,
// contact sheet, manifest, viewer page, options. They do not depend on one another, except the
// viewer page on input.png: written side by side (the contact sheet, its outline renders and its
// PNG, is the longest).
void WriteFamilyFiles(const std::filesystem::path& out, const std::filesystem::path& input, const StageResults& r, const RunOptions& options,
                      const ViewFiles& views);

}  // namespace svg360
