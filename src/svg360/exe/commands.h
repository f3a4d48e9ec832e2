// `svg360 <command>`: each command registers its options on a CLI11 subcommand and runs through a
// thin Run* wrapper over the reusable library functions.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "svg360/exe/run_flags.h"
#include "svg360/pipeline/options.h"

namespace svg360::cli {

using Action = std::function<int()>;

// Each Add* registers one subcommand and returns what to run when it is chosen.
Action AddRunCommand(CLI::App& app, const GlobalOptions& global);
Action AddInspectCommand(CLI::App& app, const GlobalOptions& global);
Action AddBenchCommand(CLI::App& app, const GlobalOptions& global);
Action AddEditCommand(CLI::App& app, const GlobalOptions& global);
Action AddCompareCommand(CLI::App& app, const GlobalOptions& global);
Action AddEvalCommand(CLI::App& app, const GlobalOptions& global);
Action AddAblationCommand(CLI::App& app, const GlobalOptions& global);
Action AddBenchSplatCommand(CLI::App& app, const GlobalOptions& global);
Action AddBench3dCommand(CLI::App& app, const GlobalOptions& global);
Action AddFidelityCommand(CLI::App& app, const GlobalOptions& global);
Action AddBatchCommand(CLI::App& app, const GlobalOptions& global);
Action AddBatchReportCommand(CLI::App& app, const GlobalOptions& global);
Action AddSpritesCommand(CLI::App& app, const GlobalOptions& global);
Action AddServeCommand(CLI::App& app, const GlobalOptions& global);
Action AddCorpusCommand(CLI::App& app, const GlobalOptions& global);

// The SVG files named by `inputs` (files, or folders whose *.svg are taken), sorted; throws
// InputError for a missing path or when there is none. `command` names the caller in messages.
std::vector<std::filesystem::path> CollectSvgFiles(const std::vector<std::string>& inputs, const std::string& command);

}  // namespace svg360::cli
