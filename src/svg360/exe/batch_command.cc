// `svg360 batch` and `svg360 batch-report`: a catalogue of SVGs, one child process per item, a
// resumable ledger, shards for Slurm / Kubernetes / GNU parallel, and the merged report.
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>

#include "svg360/batch/batch.h"
#include "svg360/batch/report.h"
#include "svg360/exe/commands.h"
#include "svg360/util/error.h"
#include "svg360/util/text.h"

namespace fs = std::filesystem;

namespace svg360::cli {

namespace {

// "0", "512M", "4G", "1.5GiB", "2000000000": bytes.
int64_t ParseBytes(const std::string& text, const std::string& what) {
  size_t used = 0;
  const double value = LeadingNumber(text, used);
  if (used == 0 || value < 0) throw InputError(what + ": expected a size like 4G or 512M, got '" + text + "'");
  std::string unit = text.substr(used);
  for (const char* suffix : {"iB", "B"}) {
    if (unit.size() > 1 && unit.ends_with(suffix)) unit.resize(unit.size() - std::strlen(suffix));
  }
  double scale = 1;
  if (unit == "K" || unit == "k") scale = 1024.0;
  else if (unit == "M" || unit == "m") scale = 1024.0 * 1024;
  else if (unit == "G" || unit == "g") scale = 1024.0 * 1024 * 1024;
  else if (unit == "T" || unit == "t") scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!unit.empty() && unit != "B") throw InputError(what + ": unknown unit in '" + text + "' (use K, M, G or T)");
  return static_cast<int64_t>(value * scale);
}

// SHA-256 of what makes two runs of an item the same: the resolved options (not the thread count
// or the debug folder, which change no output byte) and the program's version.
std::string OptionsHash(const RunOptions& options) {
  nlohmann::json j = options.ToJson();
  j.erase("threads");
  j["svg360_version"] = SVG360_VERSION;
  return batch::Sha256Hex(j.dump());
}

}  // namespace

Action AddBatchCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::vector<std::string> inputs;
    std::string output, item_memory = "8G", shard = "none";
    batch::BatchOptions options;
  };
  auto state = std::make_shared<State>();
  batch::BatchOptions& o = state->options;
  cmd.add_option("inputs", state->inputs, "SVG files, folders (searched recursively) or @list.txt (one path a line)")
      ->required();
  cmd.add_option("-o,--output", state->output, "output folder: OUTDIR/<relative path without .svg>/ per item")->required();
  cmd.add_option("-j,--jobs", o.jobs, "items at once (each gets cores / jobs threads)")->capture_default_str();
  cmd.add_option("--item-timeout", o.limits.timeout_seconds, "seconds an item may run before it is killed (0 = none)")
      ->capture_default_str();
  cmd.add_option("--item-memory", state->item_memory, "address space an item may use, e.g. 4G (0 = none)")
      ->capture_default_str();
  cmd.add_flag("--fail-fast", o.fail_fast, "stop starting items after the first failure");
  cmd.add_flag("--resume", o.resume, "skip items the ledger has ok with the same input and options; run the rest");
  cmd.add_flag("--force", o.force, "start again over an existing ledger");
  cmd.add_option("--shard", state->shard,
                 "I/N: the items whose stable hash is I mod N | auto | auto/N: from Slurm, Kubernetes "
                 "(JOB_COMPLETION_INDEX), GNU parallel (PARALLEL_SEQ) or SVG360_SHARD_INDEX/COUNT")
      ->capture_default_str();
  cmd.add_flag("!--no-progress", o.progress, "no progress lines on stderr");
  const RunOptionSet run = AddRunOptions(cmd, global, /*with_exports=*/false);
  return [state, run, &global]() {
    batch::BatchOptions& options = state->options;
    const RunOptions resolved = run.resolve();  // bad run options fail here, before any item
    options.run_args = GivenRunFlags(run.options);
    if (global.verbose) options.run_args.push_back("-v");
    options.options_sha256 = OptionsHash(resolved);
    options.limits.memory_bytes = ParseBytes(state->item_memory, "--item-memory");
    options.shard = batch::ParseShard(state->shard, batch::ProcessEnvironment());
    options.cores = global.threads;
    options.program = batch::SelfExecutable();
    CheckOption(global.debug_dir.empty(), "--debug-dir", "names one folder; run single items with svg360 run to dump them");
    const std::vector<batch::BatchItem> items = batch::CollectBatchItems(state->inputs, state->output);
    const batch::BatchSummary summary = batch::RunBatch(items, state->output, options);
    std::cerr << "svg360 batch: " << summary.ok << " ok, " << summary.failed << " failed";
    if (summary.already_done > 0) std::cerr << ", " << summary.already_done << " already done";
    if (summary.not_tried > 0) std::cerr << ", " << summary.not_tried << " not tried (--fail-fast)";
    std::cerr << " of " << summary.total << "; ledger " << summary.ledger.string() << "\n";
    if (summary.interrupted) {
      std::cerr << "svg360 batch: interrupted; the ledger is valid, --resume continues\n";
    }
    return summary.ExitCode();
  };
}

Action AddBatchReportCommand(CLI::App& cmd, const GlobalOptions&) {
  struct State {
    std::vector<std::string> outdirs;
    std::string html, json;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("outdirs", state->outdirs, "batch output folders (one per shard, or one shared)")->required();
  cmd.add_option("--html", state->html, "the catalogue page (default: FIRST_OUTDIR/index.html)");
  cmd.add_option("--json", state->json, "also write the summary as JSON here ('-' = stdout)");
  return [state]() {
    std::vector<fs::path> outdirs(state->outdirs.begin(), state->outdirs.end());
    const batch::BatchReport report = batch::MergeLedgers(outdirs);
    const fs::path html = state->html.empty() ? outdirs.front() / "index.html" : fs::path(state->html);
    batch::WriteCatalogueHtml(report, html);
    if (state->json == "-") {
      std::cout << report.ToJson().dump(2) << "\n";
    } else {
      std::cout << report.ToText() << "catalogue: " << html.string() << "\n";
      if (!state->json.empty()) {
        std::ofstream out(state->json);
        out << report.ToJson().dump(2) << "\n";
        if (!out) throw InputError(state->json + ": cannot write");
      }
    }
    return report.failed + report.skipped > 0 || report.done_twice > 0 ? 3 : 0;
  };
}

}  // namespace svg360::cli
