#include "svg360/pipeline/pipeline.h"

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "svg360/util/image.h"
#include "svg360/util/output_dir.h"

namespace fs = std::filesystem;

namespace svg360 {

struct ThreadScope::Impl {
  tbb::global_control control;
  explicit Impl(int threads)
      : control(tbb::global_control::max_allowed_parallelism,
                threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency())) {}
};
ThreadScope::ThreadScope(int threads) : impl_(new Impl(threads)) {}
ThreadScope::~ThreadScope() { delete impl_; }

namespace {
void WriteJson(const fs::path& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}
}  // namespace

RunSummary RunPipeline(const fs::path& input, const fs::path& output, const RunOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  ThreadScope threads(options.threads);
  AtomicOutputDir out(output, options.force);

  // Stage 1 — input: parse, sanitize, rasterize, parts, part map, palette.
  const Drawing drawing = LoadDrawing(input, options.input);
  spdlog::info("input: {} parts, {} palette colours, canvas {}x{}", drawing.parts.size(), drawing.palette.size(),
               drawing.size(), drawing.size());
  WritePng(out.path() / "input.png", drawing.raster);
  WritePng(out.path() / "partmap.png", ColorizeLabels(drawing.part_map));
  WriteJson(out.path() / "parts.json", {{"parts", PartsToJson(drawing)}, {"palette", PaletteToJson(drawing)}});
  if (!options.debug_dir.empty()) WriteInputDebug(drawing, options.debug_dir / "input");

  nlohmann::json resolved = options.ToJson();
  resolved["input_file"] = input.string();
  WriteJson(out.path() / "options.json", resolved);
  out.Commit();

  RunSummary summary;
  summary.parts = static_cast<int>(drawing.parts.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace svg360
