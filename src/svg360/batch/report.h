// `svg360 batch-report`: the ledgers of one or several batch output folders (shards) merged into
// one summary and a catalogue page.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "svg360/batch/ledger.h"

namespace svg360::batch {

// One item as the merged ledgers see it: its latest entry and the folder that holds its family.
struct ReportItem {
  LedgerEntry entry;
  std::filesystem::path outdir;
  int attempts = 0;  // ledger lines for this item over all ledgers (runs, reruns after failure)
  // The most ok lines of one piece of work (same input and options hashes): more than one means
  // the item was done twice. A rerun with other options is new work, not a repeat.
  int ok_lines = 0;
};

struct BatchReport {
  std::vector<ReportItem> items;  // sorted by key
  int ok = 0, failed = 0, skipped = 0;
  double p50_seconds = 0, p95_seconds = 0;  // over items that ran (ok or failed)
  double total_seconds = 0;
  int views = 0, paths = 0;
  int done_twice = 0;  // items done twice (ReportItem::ok_lines > 1)

  nlohmann::json ToJson() const;
  // The text summary: counts, percentiles, then each failure with its message.
  std::string ToText() const;
};

// Merges every batch*.jsonl in `outdirs`; the same key in two folders is an InputError.
BatchReport MergeLedgers(const std::vector<std::filesystem::path>& outdirs);

// The catalogue page: a card per family with its turntable (turntable.svg, animated) linking to
// its viewer (index.html), failures listed with their reasons. Links are relative to the page.
void WriteCatalogueHtml(const BatchReport& report, const std::filesystem::path& html_path);

}  // namespace svg360::batch
