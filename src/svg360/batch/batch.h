// `svg360 batch`: a catalogue of SVGs turned into families, one child process per item, with a
// ledger that makes a killed batch resumable and shards that spread it over machines.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "svg360/batch/child.h"
#include "svg360/batch/items.h"
#include "svg360/batch/ledger.h"

namespace svg360::batch {

struct BatchOptions {
  // Items run at once. Default 1.
  int jobs = 1;
  // Cores the batch may use (0 = all of this machine's). Each item gets cores / jobs threads, so
  // jobs x threads <= cores; more jobs than cores is refused.
  int cores = 0;
  // Per item: wall-clock limit (default 300 s) and address-space limit (default 8 GiB, which
  // also bounds a run's own --max-memory plan; 0 = none).
  ChildLimits limits{300.0, int64_t{8} << 30};
  // Stop starting items after the first failure; the items not tried are ledgered as skipped.
  bool fail_fast = false;
  // Skip items whose last ledger line is ok with the same input and options hashes and whose
  // output folder exists; run everything else again.
  bool resume = false;
  // Start again over an existing ledger (it is emptied; output folders are replaced item by item).
  bool force = false;
  ShardSpec shard;
  // The svg360 binary each item runs (default: this program) and the `run` options given to the
  // batch, passed through to every item unchanged.
  std::string program;
  std::vector<std::string> run_args;
  // SHA-256 of the resolved run options: ledgered, and compared by --resume.
  std::string options_sha256;
  // Progress on stderr: a line per finished item (one refreshed line on a terminal).
  bool progress = true;

  void Check() const;
  // Threads per item: max(1, cores / jobs).
  int ThreadsPerItem() const;
};

struct BatchSummary {
  int total = 0;       // items of this shard
  int ok = 0;          // finished ok in this run
  int failed = 0;      // failed in this run
  int already_done = 0;  // skipped by --resume
  int not_tried = 0;   // skipped after --fail-fast
  bool interrupted = false;
  std::filesystem::path ledger;
  // 0 all ok, 3 some failed, 130 interrupted.
  int ExitCode() const;
};

// Runs the items of `options.shard` into `outdir` (created if missing). Throws InputError when
// outdir holds this shard's ledger and neither resume nor force is set.
BatchSummary RunBatch(const std::vector<BatchItem>& items, const std::filesystem::path& outdir,
                      const BatchOptions& options);

// The ledger entry of a child that ended (exposed for tests): status and exit class from the exit
// code, signal, time-out and the last "svg360: ..." line it wrote; views and paths from the
// family's manifest.json when ok.
LedgerEntry ClassifyOutcome(const ChildOutcome& outcome, const ChildLimits& limits,
                            const std::filesystem::path& family_dir);

// Removes what a killed run of item `key` may leave beside its output folder: `.NAME.tmp-PID`
// (and `.NAME.tmp-PID.old`). Never touches other items' folders.
void RemoveLeftovers(const std::filesystem::path& outdir, const std::string& key);

}  // namespace svg360::batch
