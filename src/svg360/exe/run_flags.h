// The flags of `svg360 run` (shared by `svg360 batch` and the Python module's make_family): each
// stage's options registered on a CLI11 command, and what they parse into resolved as checked
// RunOptions.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "svg360/pipeline/options.h"

namespace svg360::cli {

// Options every command shares.
struct GlobalOptions {
  int threads = 0;
  bool verbose = false;
  std::string debug_dir;
};

// Registers the options of the input stage on `cmd` (`svg360 inspect` has them too).
void AddInputOptions(CLI::App& cmd, InputOptions& input, std::string& parts);

// The options of `svg360 run` other than its input, output and --force, registered on `cmd`
// (`svg360 batch` shares them). `options` lists what was registered; `resolve` turns what was
// parsed into checked RunOptions (InputError on a bad value). Exports name one file each, so
// `with_exports = false` leaves them out (a batch writes many families).
struct RunOptionSet {
  std::vector<CLI::Option*> options;
  std::function<RunOptions()> resolve;
};
RunOptionSet AddRunOptions(CLI::App& cmd, const GlobalOptions& global, bool with_exports);

}  // namespace svg360::cli
