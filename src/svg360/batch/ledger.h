// The batch ledger: one JSON line per finished item, appended and flushed to disk per item, so a
// batch killed at any moment (kill -9 included) leaves a valid record of what is done.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace svg360::batch {

struct LedgerEntry {
  std::string key;           // the item (BatchItem::key); its output folder is OUTDIR/key
  std::string input;         // the input path as found
  std::string input_sha256;  // of the input's bytes
  std::string options_sha256;  // of the resolved run options (what makes two runs the same)
  std::string status;        // ok | failed | skipped (not tried: --fail-fast stopped the batch)
  // ok | input (bad SVG or option, exit 2) | internal (exit 1) | memory (over --item-memory) |
  // timeout (over --item-timeout) | crash (killed by a signal) | interrupted | skipped
  std::string exit_class;
  int exit_code = 0;         // the child's exit code, or 128 + signal
  std::string message;       // svg360's one-line message ("" when ok)
  double seconds = 0;        // wall time of the child
  int views = 0;
  int paths = 0;             // paths over all views
  int64_t peak_memory_bytes = 0;  // the child's peak resident memory
  std::string finished;      // UTC time, ISO 8601
  std::string shard;         // "I/N", or "" when not sharded

  nlohmann::json ToJson() const;
  static LedgerEntry FromJson(const nlohmann::json& j);
};

// The ledger file of a run: batch.jsonl, or batch.shard-I-of-N.jsonl for a shard, so shards
// that share an output folder never append to the same file.
std::filesystem::path LedgerPath(const std::filesystem::path& outdir, int shard_index, int shard_count);

// Every ledger in `outdir` (batch*.jsonl), read line by line. A last line cut short by a kill
// (no newline, not JSON) is ignored; any other bad line is an InputError naming file and line.
std::vector<LedgerEntry> ReadLedgers(const std::filesystem::path& outdir);

// The last entry of every key: what the ledgers say about each item now.
std::map<std::string, LedgerEntry> LatestByKey(const std::vector<LedgerEntry>& entries);

// Appends entries to one ledger file. Opening repairs a torn last line (truncates the file to its
// last newline); each Append is one write() of the whole line followed by fsync().
class LedgerWriter {
 public:
  LedgerWriter(const std::filesystem::path& path, bool truncate);
  ~LedgerWriter();
  LedgerWriter(const LedgerWriter&) = delete;
  LedgerWriter& operator=(const LedgerWriter&) = delete;
  void Append(const LedgerEntry& entry);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

// UTC now as 2026-12-17T03:04:05.123Z (milliseconds, so entries of one run order by time).
std::string UtcNow();

}  // namespace svg360::batch
