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

// The options of `options` that were given, as flags in registration order ("--name=value", one
// per value; "--name" for a flag), exports (--export-*) left out: the same options give the same
// list however they were ordered (RunOptions::flags, a batch's arguments for its items).
std::vector<std::string> GivenRunFlags(const std::vector<CLI::Option*>& options);

// `flags` (as GivenRunFlags writes them) parsed into checked RunOptions through the same
// registration; `context` names the source in messages. InputError on a bad flag.
RunOptions ParseRunFlagList(const std::vector<std::string>& flags, const GlobalOptions& global, const std::string& context);

}  // namespace svg360::cli
