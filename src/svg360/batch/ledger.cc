#include "svg360/batch/ledger.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>

#include "svg360/util/error.h"

namespace fs = std::filesystem;

namespace svg360::batch {

nlohmann::json LedgerEntry::ToJson() const {
  // Keys in a fixed order (nlohmann sorts them), numbers as numbers: one line a machine can read.
  return {{"key", key},
          {"input", input},
          {"input_sha256", input_sha256},
          {"options_sha256", options_sha256},
          {"status", status},
          {"exit_class", exit_class},
          {"exit_code", exit_code},
          {"message", message},
          {"seconds", seconds},
          {"views", views},
          {"paths", paths},
          {"peak_memory_bytes", peak_memory_bytes},
          {"finished", finished},
          {"shard", shard}};
}

LedgerEntry LedgerEntry::FromJson(const nlohmann::json& j) {
  LedgerEntry e;
  e.key = j.at("key").get<std::string>();
  e.input = j.value("input", "");
  e.input_sha256 = j.value("input_sha256", "");
  e.options_sha256 = j.value("options_sha256", "");
  e.status = j.at("status").get<std::string>();
  e.exit_class = j.value("exit_class", "");
  e.exit_code = j.value("exit_code", 0);
  e.message = j.value("message", "");
  e.seconds = j.value("seconds", 0.0);
  e.views = j.value("views", 0);
  e.paths = j.value("paths", 0);
  e.peak_memory_bytes = j.value("peak_memory_bytes", int64_t{0});
  e.finished = j.value("finished", "");
  e.shard = j.value("shard", "");
  return e;
}

fs::path LedgerPath(const fs::path& outdir, int shard_index, int shard_count) {
  if (shard_count <= 1) return outdir / "batch.jsonl";
  return outdir / ("batch.shard-" + std::to_string(shard_index) + "-of-" + std::to_string(shard_count) + ".jsonl");
}

std::vector<LedgerEntry> ReadLedgers(const fs::path& outdir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(outdir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.starts_with("batch") && name.ends_with(".jsonl")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<LedgerEntry> entries;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    size_t start = 0;
    int number = 0;
    while (start < text.size()) {
      ++number;
      const size_t end = text.find('\n', start);
      const bool torn = end == std::string::npos;  // the last write was cut short
      const std::string line = text.substr(start, torn ? std::string::npos : end - start);
      start = torn ? text.size() : end + 1;
      if (line.empty()) continue;
      try {
        entries.push_back(LedgerEntry::FromJson(nlohmann::json::parse(line)));
      } catch (const std::exception& e) {
        if (torn) break;
        throw InputError(file.string() + ":" + std::to_string(number) + ": not a ledger line: " + e.what());
      }
    }
  }
  return entries;
}

std::map<std::string, LedgerEntry> LatestByKey(const std::vector<LedgerEntry>& entries) {
  std::map<std::string, LedgerEntry> latest;
  for (const LedgerEntry& e : entries) {
    auto it = latest.find(e.key);
    if (it == latest.end() || it->second.finished <= e.finished) latest[e.key] = e;
  }
  return latest;
}

LedgerWriter::LedgerWriter(const fs::path& path, bool truncate) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) throw InputError(path.string() + ": cannot open ledger: " + std::strerror(errno));
  // Repair: drop a line that a kill cut short, so the next line starts on its own.
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!text.empty() && text.back() != '\n') {
    const size_t last_newline = text.rfind('\n');
    const off_t keep = last_newline == std::string::npos ? 0 : static_cast<off_t>(last_newline + 1);
    if (::ftruncate(fd_, keep) != 0) throw InputError(path.string() + ": cannot repair ledger: " + std::strerror(errno));
  }
}

LedgerWriter::~LedgerWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void LedgerWriter::Append(const LedgerEntry& entry) {
  const std::string line = entry.ToJson().dump() + "\n";
  size_t written = 0;
  while (written < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(path_.string() + ": cannot append to ledger: " + std::strerror(errno));
    written += static_cast<size_t>(n);
  }
  ::fsync(fd_);
}

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms % 1000));
  return buffer;
}

}  // namespace svg360::batch
