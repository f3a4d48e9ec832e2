// `svg360 fidelity` (issue 40): does view 0 reproduce the drawing, whatever it is made of? Every
// SVG given runs as `svg360 run` would (into a temporary folder), then eval's front metrics judge
// its view 0 against the input over the input's canvas, and the manifest says whether every view
// shows a part and whether view 0's neighbours keep its parts. A drawing svg360 refuses (exit 2)
// is reported with its message: refusing is allowed, drawing wrong is not.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "svg360/eval/report.h"
#include "svg360/pipeline/options.h"

namespace svg360 {

struct FidelityOptions {
  RunOptions run;                 // as for `svg360 run` (default 512 px, 51 views)
  double min_alpha_iou = 0.98;    // view 0 against the input, alpha at 128
  double max_delta_e = 1.0;       // mean CIEDE2000 over the input's foreground
  // Files (by name) known to fail, with why (the issue item): reported as such; with `check`,
  // one of them that passes is an error too, so the list stays true.
  std::map<std::string, std::string> known_failures;
  void Check() const;
};

struct FidelityRow {
  std::string set, name;        // the folder and the file ("gt3d", "animal-deer" for gt3d inputs)
  bool refused = false;
  std::string message;          // svg360's message when refused
  double alpha_iou = 0, delta_e = 0;
  int min_parts = 0;            // fewest parts any view shows
  double neighbour_parts = 0;   // fewest of view 0's parts a neighbour of view 0 keeps (share)
  bool pass = false;            // refused, or every threshold met
  std::string known_failure;    // why, when listed
};

struct FidelityResult {
  std::vector<FidelityRow> rows;
  BenchReport report;
  int unexpected = 0;  // failures not listed, and listed ones that now pass
};

// Runs every file (progress on stderr). Thread-safe outputs: the same bytes whatever the threads.
FidelityResult RunFidelity(const std::vector<std::filesystem::path>& files, const FidelityOptions& options);

// A known-failures file: one "NAME<TAB>why" per line, '#' comments. InputError when unreadable.
std::map<std::string, std::string> ReadKnownFailures(const std::filesystem::path& path);

}  // namespace svg360
