// libsvg360's public interface: one SVG in, a family of editable multiview SVGs out.
//
//   #include <svg360/svg360.h>
//   svg360::FamilyOptions options;          // defaults = `svg360 run`'s defaults
//   options.size = 256;
//   const svg360::FamilyResult r = svg360::MakeFamily("cat.svg", "out/cat", options);
//   if (!r.ok) std::cerr << r.error << "\n";  // one line naming the file and the problem
//
// The output folder is what `svg360 run` writes (views/NNN_*.svg, manifest.json, index.html,
// turntable.svg, ...), written atomically. Link with find_package(svg360) -> svg360::svg360, or
// pkg-config svg360. Only standard-library types cross this header.
#pragma once

#include <string>

// The library is built with hidden symbols; these are the ones it exports.
#define SVG360_API __attribute__((visibility("default")))

namespace svg360 {

// The options of one family. Every field has `svg360 run`'s default; the command line's other
// options keep their defaults here.
struct FamilyOptions {
  int size = 512;                  // --size: raster side in pixels (the canvas's longest side)
  std::string grid = "default";    // --grid: default (51 views) | yaw=A:B:S,pitch=C:D:S | Y/P;Y/P;...
  std::string lifter = "inflate";  // --lifter: inflate | ply:FILE | mesh:FILE | views:DIR
  std::string shape = "auto";      // --shape: auto | inflate | revolve | extrude | round
  std::string frame = "canvas";    // --frame: canvas | fit | input
  int threads = 0;                 // worker threads, 0 = all cores (outputs are the same bytes)
  bool force = false;              // replace an existing output folder
};

struct FamilyResult {
  bool ok = false;
  // When !ok: one line naming the file and the problem; bad_input is true when the input or the
  // options are at fault (`svg360 run` exits 2), false for an internal error (exit 1).
  std::string error;
  bool bad_input = false;
  int views = 0, parts = 0;
  long long paths = 0;   // over all views
  double seconds = 0;    // wall time of the run
};

// Lifts `input_svg`, renders, vectorizes and refines every view into `output_dir`. Never throws.
SVG360_API FamilyResult MakeFamily(const std::string& input_svg, const std::string& output_dir,
                        const FamilyOptions& options = {});

// The library's version, e.g. "0.1.0".
SVG360_API const char* Version();

}  // namespace svg360
