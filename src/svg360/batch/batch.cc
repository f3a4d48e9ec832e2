#include "svg360/batch/batch.h"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"
#include "svg360/util/progress.h"

namespace fs = std::filesystem;

namespace svg360::batch {

namespace {

// Input files larger than this are not hashed (the run refuses them anyway, by --max-file-bytes).
constexpr size_t kMaxHashedInputBytes = size_t{1} << 30;

std::string FormatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, s / 60 % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  }
  return buffer;
}

// svg360's one-line message from a child's stderr: its last "svg360: " line, prefix removed.
std::string LastMessage(const std::string& stderr_text) {
  std::istringstream in(stderr_text);
  std::string line, message, last_nonempty;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last_nonempty = line;
    if (line.starts_with("svg360: ") && line.find("info:") == std::string::npos) message = line;
  }
  if (message.empty()) message = last_nonempty;
  for (const char* prefix : {"svg360: error: ", "svg360: "}) {
    if (message.starts_with(prefix)) {
      message.erase(0, std::strlen(prefix));
      break;
    }
  }
  return message;
}

void ReadFamilyCounts(const fs::path& family_dir, LedgerEntry& entry) {
  std::ifstream in(family_dir / "manifest.json");
  if (!in) throw std::runtime_error("exit 0 but no manifest.json in " + family_dir.string());
  const nlohmann::json manifest = nlohmann::json::parse(in);
  const nlohmann::json& views = manifest.at("views");
  entry.views = static_cast<int>(views.size());
  entry.paths = 0;
  for (const nlohmann::json& v : views) entry.paths += v.value("paths", 0);
}

// Everything about one item that the scheduler tracks.
struct Job {
  const BatchItem* item = nullptr;
  std::string input_sha256;
  std::unique_ptr<ChildProcess> child;
};

class Scheduler {
 public:
  Scheduler(const fs::path& outdir, const BatchOptions& options, LedgerWriter& ledger, BatchSummary& summary)
      : outdir_(outdir), options_(options), ledger_(ledger), summary_(summary),
        start_(std::chrono::steady_clock::now()) {}

  void Run(std::deque<const BatchItem*> pending, int to_run) {
    to_run_ = to_run;
    while (!pending.empty() || !running_.empty()) {
      if (ReceivedSignal() != 0) return Interrupt();
      while (!pending.empty() && static_cast<int>(running_.size()) < options_.jobs && !stopping_) {
        Start(*pending.front());
        pending.pop_front();
      }
      if (stopping_ && !pending.empty()) {
        for (const BatchItem* item : pending) RecordNotTried(*item);
        pending.clear();
      }
      WaitForOutput();
      for (auto it = running_.begin(); it != running_.end();) {
        if ((*it)->child->Poll()) {
          Finish(**it);
          it = running_.erase(it);
        } else {
          ++it;
        }
      }
    }
    if (options_.progress && isatty(STDERR_FILENO)) std::cerr << "\n";
  }

 private:
  void Start(const BatchItem& item) {
    auto job = std::make_unique<Job>();
    job->item = &item;
    RemoveLeftovers(outdir_, item.key);
    try {
      job->input_sha256 = Sha256Hex(ReadFileLimited(item.input, kMaxHashedInputBytes));
    } catch (const InputError& e) {  // unreadable: ledgered as failed without starting a child
      LedgerEntry entry = BaseEntry(*job);
      entry.status = "failed";
      entry.exit_class = "input";
      entry.exit_code = 2;
      entry.message = e.what();
      Record(entry);
      return;
    }
    std::vector<std::string> argv = {options_.program, "--threads", std::to_string(options_.ThreadsPerItem()), "run",
                                     item.input.string(), "-o", (outdir_ / item.key).string(), "--force"};
    argv.insert(argv.end(), options_.run_args.begin(), options_.run_args.end());
    job->child = std::make_unique<ChildProcess>(argv, options_.limits);
    running_.push_back(std::move(job));
  }

  // Sleeps until a child writes to stderr or 50 ms pass (children are reaped by polling, which
  // also catches the time limits).
  void WaitForOutput() {
    std::vector<pollfd> fds;
    for (const auto& job : running_) {
      if (job->child->stderr_fd() >= 0) fds.push_back({job->child->stderr_fd(), POLLIN, 0});
    }
    if (fds.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } else {
      poll(fds.data(), fds.size(), 50);
    }
  }

  LedgerEntry BaseEntry(const Job& job) const {
    LedgerEntry entry;
    entry.key = job.item->key;
    entry.input = job.item->input.string();
    entry.input_sha256 = job.input_sha256;
    entry.options_sha256 = options_.options_sha256;
    if (options_.shard.Sharded()) entry.shard = std::to_string(options_.shard.index) + "/" + std::to_string(options_.shard.count);
    return entry;
  }

  void Finish(Job& job) {
    LedgerEntry entry = ClassifyOutcome(job.child->outcome(), options_.limits, outdir_ / job.item->key);
    const LedgerEntry base = BaseEntry(job);
    entry.key = base.key;
    entry.input = base.input;
    entry.input_sha256 = base.input_sha256;
    entry.options_sha256 = base.options_sha256;
    entry.shard = base.shard;
    if (entry.status != "ok") RemoveLeftovers(outdir_, job.item->key);
    Record(entry);
  }

  void RecordNotTried(const BatchItem& item) {
    Job job;
    job.item = &item;
    LedgerEntry entry = BaseEntry(job);
    entry.status = "skipped";
    entry.exit_class = "skipped";
    entry.message = "not tried: --fail-fast stopped the batch";
    Record(entry);
  }

  void Record(LedgerEntry& entry) {
    entry.finished = UtcNow();
    ledger_.Append(entry);
    if (entry.status == "ok") ++summary_.ok;
    if (entry.status == "failed") ++summary_.failed;
    if (entry.status == "skipped") ++summary_.not_tried;
    if (entry.status == "failed" && options_.fail_fast) stopping_ = true;
    ++finished_;
    Report(entry);
  }

  void Report(const LedgerEntry& entry) const {
    if (!options_.progress) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0 ? finished_ / elapsed * 60 : 0;
    const double eta = finished_ > 0 ? elapsed / finished_ * (to_run_ - finished_) : 0;
    const bool tty = isatty(STDERR_FILENO);
    if (entry.status == "failed") {
      std::cerr << (tty ? "\r\033[K" : "") << "svg360 batch: failed " << entry.key << " (" << entry.exit_class
                << "): " << entry.message << "\n";
    }
    std::ostringstream line;
    line << "svg360 batch: " << summary_.ok + summary_.failed + summary_.already_done << "/" << summary_.total
         << " done, " << summary_.failed << " failed";
    if (summary_.already_done > 0) line << ", " << summary_.already_done << " done before";
    char figures[96];
    std::snprintf(figures, sizeof figures, " | %.1f items/min, ETA %s", rate, FormatDuration(eta).c_str());
    line << figures;
    if (tty) {
      std::cerr << "\r\033[K" << line.str() << std::flush;
    } else {
      std::cerr << line.str() << " | " << entry.key << " " << entry.status << "\n";
    }
  }

  // Ctrl-C or SIGTERM: the running items are stopped (their temporary folders go with them) and
  // not ledgered, so --resume runs them again; the ledger stays valid.
  void Interrupt() {
    for (auto& job : running_) {
      job->child->Stop(2.0);
      RemoveLeftovers(outdir_, job->item->key);
    }
    running_.clear();
    summary_.interrupted = true;
    if (options_.progress && isatty(STDERR_FILENO)) std::cerr << "\n";
  }

  const fs::path& outdir_;
  const BatchOptions& options_;
  LedgerWriter& ledger_;
  BatchSummary& summary_;
  std::chrono::steady_clock::time_point start_;
  std::vector<std::unique_ptr<Job>> running_;
  bool stopping_ = false;
  int finished_ = 0;
  int to_run_ = 0;
};

}  // namespace

void BatchOptions::Check() const {
  CheckOption(jobs >= 1, "--jobs", "must be at least 1");
  CheckOption(cores >= 0, "--threads", "must be 0 (all cores) or more");
  const int available = cores > 0 ? cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CheckOption(jobs <= available, "--jobs",
              std::to_string(jobs) + " items at once would need more than the " + std::to_string(available) +
                  " cores there are (jobs x threads <= cores)");
  CheckOption(limits.timeout_seconds >= 0, "--item-timeout", "must be 0 (none) or more seconds");
  CheckOption(limits.memory_bytes == 0 || limits.memory_bytes >= (int64_t{64} << 20), "--item-memory",
              "must be 0 (none) or at least 64 MiB");
  CheckOption(!(resume && force), "--resume", "and --force contradict each other");
  CheckOption(!program.empty(), "batch", "no svg360 program to run");
  shard.Check();
}

int BatchOptions::ThreadsPerItem() const {
  const int available = cores > 0 ? cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, available / jobs);
}

int BatchSummary::ExitCode() const {
  if (interrupted) return 130;
  return failed > 0 || not_tried > 0 ? 3 : 0;
}

LedgerEntry ClassifyOutcome(const ChildOutcome& outcome, const ChildLimits& limits, const fs::path& family_dir) {
  LedgerEntry entry;
  entry.seconds = outcome.seconds;
  entry.peak_memory_bytes = outcome.peak_memory_bytes;
  entry.exit_code = outcome.signal != 0 ? 128 + outcome.signal : outcome.exit_code;
  const std::string message = LastMessage(outcome.stderr_tail);
  entry.status = "failed";
  if (outcome.timed_out) {
    entry.exit_class = "timeout";
    char text[96];
    std::snprintf(text, sizeof text, "over the item time limit of %g s (killed)", limits.timeout_seconds);
    entry.message = text;
  } else if (outcome.signal != 0) {
    entry.exit_class = "crash";
    const char* name = sigabbrev_np(outcome.signal);
    entry.message = "killed by signal " + std::to_string(outcome.signal) + (name ? std::string(" (SIG") + name + ")" : "");
    if (!message.empty()) entry.message += ": " + message;
  } else if (outcome.exit_code == 0) {
    try {
      ReadFamilyCounts(family_dir, entry);
      entry.status = "ok";
      entry.exit_class = "ok";
    } catch (const std::exception& e) {
      entry.exit_class = "internal";
      entry.message = e.what();
    }
  } else if (outcome.exit_code == 2) {
    entry.exit_class = "input";
    entry.message = message;
  } else if (outcome.exit_code == 130) {
    entry.exit_class = "interrupted";
    entry.message = message;
  } else {
    const bool out_of_memory = message.find("bad_alloc") != std::string::npos ||
                               message.find("Cannot allocate memory") != std::string::npos ||
                               message.find("Insufficient memory") != std::string::npos;
    entry.exit_class = out_of_memory && limits.memory_bytes > 0 ? "memory" : "internal";
    entry.message = outcome.exit_code == 127 ? "cannot start the svg360 program" : message;
    if (entry.exit_class == "memory") {
      entry.message = "over the item memory limit of " + std::to_string(limits.memory_bytes >> 20) + " MiB: " + message;
    }
  }
  return entry;
}

void RemoveLeftovers(const fs::path& outdir, const std::string& key) {
  const fs::path target = outdir / key;
  const fs::path parent = target.parent_path();
  const std::string prefix = "." + target.filename().string() + ".tmp-";
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    // Only ".NAME.tmp-PID" and ".NAME.tmp-PID.old" (the AtomicOutputDir names).
    std::string rest = name.substr(prefix.size());
    if (rest.ends_with(".old")) rest.resize(rest.size() - 4);
    if (rest.empty() || rest.find_first_not_of("0123456789") != std::string::npos) continue;
    fs::remove_all(e.path(), ec);
  }
}

BatchSummary RunBatch(const std::vector<BatchItem>& items, const fs::path& outdir, const BatchOptions& options) {
  options.Check();
  BatchSummary summary;
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec) throw InputError(outdir.string() + ": cannot create folder: " + ec.message());
  summary.ledger = LedgerPath(outdir, options.shard.index, options.shard.count);
  const bool has_ledger = fs::exists(summary.ledger) && fs::file_size(summary.ledger) > 0;
  if (has_ledger && !options.resume && !options.force) {
    throw InputError(summary.ledger.string() + ": a batch was already run here; --resume continues it, --force starts again");
  }
  std::map<std::string, LedgerEntry> done;
  if (options.resume) done = LatestByKey(ReadLedgers(outdir));

  std::deque<const BatchItem*> pending;
  for (const BatchItem& item : items) {
    if (options.shard.Sharded() && ShardOf(item.key, options.shard.count) != options.shard.index) continue;
    ++summary.total;
    const auto it = done.find(item.key);
    if (it != done.end() && it->second.status == "ok" && it->second.options_sha256 == options.options_sha256 &&
        fs::is_directory(outdir / item.key)) {
      std::string sha;
      try {
        sha = Sha256Hex(ReadFileLimited(item.input, kMaxHashedInputBytes));
      } catch (const InputError&) {
      }
      if (sha == it->second.input_sha256) {
        ++summary.already_done;
        continue;
      }
    }
    pending.push_back(&item);
  }
  LedgerWriter ledger(summary.ledger, /*truncate=*/options.force);
  if (options.progress) {
    std::cerr << "svg360 batch: " << summary.total << " items"
              << (options.shard.Sharded() ? " in shard " + std::to_string(options.shard.index) + "/" +
                                                std::to_string(options.shard.count) + " (" + options.shard.source + ")"
                                          : std::string())
              << ", " << pending.size() << " to run, " << options.jobs << " at once with " << options.ThreadsPerItem()
              << " thread" << (options.ThreadsPerItem() == 1 ? "" : "s") << " each; ledger " << summary.ledger.string()
              << "\n";
  }
  Scheduler scheduler(outdir, options, ledger, summary);
  scheduler.Run(std::move(pending), static_cast<int>(summary.total - summary.already_done));
  return summary;
}

}  // namespace svg360::batch
