#include "svg360/serve/store.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "svg360/batch/ledger.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace svg360::serve {

namespace fs = std::filesystem;

namespace {

// 16 hex digits from the system's random source: ids nobody can guess or choose.
std::string NewId() {
  std::random_device random;
  char id[17];
  std::snprintf(id, sizeof id, "%08x%08x", unsigned(random()), unsigned(random()));
  return id;
}

std::string RevisionName(int revision) {
  char name[16];
  std::snprintf(name, sizeof name, "r%04d", revision);
  return name;
}

}  // namespace

std::string ToString(FamilyStatus status) {
  switch (status) {
    case FamilyStatus::kQueued: return "queued";
    case FamilyStatus::kRunning: return "running";
    case FamilyStatus::kDone: return "done";
    case FamilyStatus::kFailed: break;
  }
  return "failed";
}

std::string SanitizeUploadName(const std::string& name) {
  std::string base = fs::path(name).filename().string();
  for (char& c : base)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '_';
  while (!base.empty() && base.front() == '.') base.erase(base.begin());  // no hidden files, no ".."
  if (base.size() > 100) base = base.substr(base.size() - 100);
  if (base.size() < 4 || base.compare(base.size() - 4, 4, ".svg") != 0) base += ".svg";
  return base == ".svg" ? "drawing.svg" : base;
}

FamilyStore::FamilyStore(fs::path data) : data_(fs::absolute(std::move(data)).lexically_normal()) {
  std::error_code ec;
  fs::create_directories(data_ / "families", ec);
  if (ec) throw InputError(data_.string() + ": cannot create the data folder: " + ec.message());
  const fs::path ledger = data_ / "serve.jsonl";
  if (fs::exists(ledger)) {
    std::ifstream in(ledger, std::ios::binary);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      const nlohmann::json event = nlohmann::json::parse(line, nullptr, false);
      if (event.is_discarded() || !event.is_object()) {
        if (in.peek() == EOF) break;  // the last line, cut short by a kill
        throw InputError(ledger.string() + ":" + std::to_string(number) + ": not a ledger line");
      }
      Apply(event);
    }
  }
  // Appends go after the last complete line (a torn one is cut off first).
  batch::LedgerWriter repair(ledger, /*truncate=*/false);
  ledger_fd_ = open(ledger.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (ledger_fd_ < 0) throw InputError(ledger.string() + ": cannot open: " + std::strerror(errno));
  RecoverAfterRestart();
}

fs::path FamilyStore::RevisionFolder(const std::string& id, int revision) const {
  return FamilyFolder(id) / RevisionName(revision);
}

fs::path FamilyStore::InputFile(const std::string& id) const {
  std::lock_guard lock(mutex_);
  return FamilyFolder(id) / "input" / families_.at(id).name;
}

void FamilyStore::Append(const nlohmann::json& event) {
  const std::string line = event.dump() + "\n";
  if (write(ledger_fd_, line.data(), line.size()) != ssize_t(line.size()) || fsync(ledger_fd_) != 0)
    throw std::runtime_error((data_ / "serve.jsonl").string() + ": cannot append: " + std::strerror(errno));
}

void FamilyStore::Apply(const nlohmann::json& e) {
  const std::string kind = e.value("event", std::string()), id = e.value("id", std::string());
  if (kind == "created") {
    FamilyRecord r;
    r.id = id;
    r.name = e.value("name", std::string("drawing.svg"));
    r.created = e.value("time", std::string());
    families_[id] = r;
    order_.push_back(id);
    return;
  }
  const auto it = families_.find(id);
  if (it == families_.end()) return;
  FamilyRecord& r = it->second;
  const int revision = e.value("revision", 0);
  std::map<int, nlohmann::json>& open = open_jobs_[id];
  if (kind == "queued") {
    r.next_revision = std::max(r.next_revision, revision + 1);
    open[revision] = e.value("edit", nlohmann::json());
    r.pending = int(open.size());
    if (r.status != FamilyStatus::kRunning) r.status = FamilyStatus::kQueued;
  } else if (kind == "started") {
    r.status = FamilyStatus::kRunning;
  } else if (kind == "done" || kind == "failed") {
    const nlohmann::json edit = open.count(revision) ? open[revision] : nlohmann::json();
    open.erase(revision);
    r.pending = int(open.size());
    if (kind == "done") {
      r.revisions.push_back(revision);
      if (!edit.is_null()) r.edits.push_back(edit);
      r.message.clear();
      r.status = r.pending > 0 ? FamilyStatus::kQueued : FamilyStatus::kDone;
    } else {
      r.message = e.value("message", std::string("failed"));
      r.status = r.pending > 0 ? FamilyStatus::kQueued : FamilyStatus::kFailed;
    }
  } else if (kind == "undo") {
    r.revisions.erase(std::remove(r.revisions.begin(), r.revisions.end(), revision), r.revisions.end());
    if (!r.edits.empty()) r.edits.erase(r.edits.end() - 1);
    r.status = FamilyStatus::kDone;
    r.message.clear();
  } else if (kind == "deleted") {
    families_.erase(it);
    order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
    open_jobs_.erase(id);
  }
}

void FamilyStore::RecoverAfterRestart() {
  for (auto& [id, open] : open_jobs_) {
    std::vector<int> revisions;
    for (const auto& job : open) revisions.push_back(job.first);
    for (const int revision : revisions) {
      const nlohmann::json event = {{"event", "failed"}, {"id", id}, {"revision", revision},
                                    {"message", "the server stopped before this run finished; upload or edit again"},
                                    {"time", batch::UtcNow()}};
      Append(event);
      Apply(event);
    }
  }
  // What no finished revision owns is a partial output (or a deleted family's leftovers).
  std::error_code ec;
  for (const fs::directory_entry& family : fs::directory_iterator(data_ / "families", ec)) {
    const std::string id = family.path().filename().string();
    const auto it = families_.find(id);
    if (it == families_.end()) {
      fs::remove_all(family.path(), ec);
      continue;
    }
    for (const fs::directory_entry& entry : fs::directory_iterator(family.path(), ec)) {
      const std::string name = entry.path().filename().string();
      const bool kept = name == "input" || std::any_of(it->second.revisions.begin(), it->second.revisions.end(),
                                                        [&](int r) { return RevisionName(r) == name; });
      if (!kept) fs::remove_all(entry.path(), ec);
    }
  }
}

FamilyRecord FamilyStore::Create(const std::string& name, const std::string& svg) {
  std::lock_guard lock(mutex_);
  std::string id = NewId();
  while (families_.count(id) || fs::exists(FamilyFolder(id))) id = NewId();
  const fs::path input = FamilyFolder(id) / "input";
  fs::create_directories(input);
  WriteFileAtomic(input / name, svg);
  const nlohmann::json event = {{"event", "created"}, {"id", id}, {"name", name}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
  return families_.at(id);
}

int FamilyStore::Queue(const std::string& id, const nlohmann::json& edit) {
  std::lock_guard lock(mutex_);
  const int revision = families_.at(id).next_revision;
  const nlohmann::json event = {{"event", "queued"}, {"id", id}, {"revision", revision}, {"edit", edit}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
  return revision;
}

void FamilyStore::Started(const std::string& id, int revision) {
  std::lock_guard lock(mutex_);
  if (!families_.count(id)) return;
  const nlohmann::json event = {{"event", "started"}, {"id", id}, {"revision", revision}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
}

void FamilyStore::Finished(const std::string& id, int revision, double seconds) {
  std::lock_guard lock(mutex_);
  if (!families_.count(id)) return;
  const nlohmann::json event = {{"event", "done"}, {"id", id}, {"revision", revision}, {"seconds", seconds}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
}

void FamilyStore::Failed(const std::string& id, int revision, const std::string& message) {
  std::lock_guard lock(mutex_);
  if (!families_.count(id)) return;
  const nlohmann::json event = {{"event", "failed"}, {"id", id}, {"revision", revision}, {"message", message}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
  std::error_code ec;
  fs::remove_all(RevisionFolder(id, revision), ec);
}

bool FamilyStore::Undo(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = families_.find(id);
  if (it == families_.end() || it->second.revisions.size() < 2 || it->second.pending > 0) return false;
  const int dropped = it->second.revisions.back();
  const nlohmann::json event = {{"event", "undo"}, {"id", id}, {"revision", dropped}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
  std::error_code ec;
  fs::remove_all(RevisionFolder(id, dropped), ec);
  return true;
}

bool FamilyStore::Delete(const std::string& id) {
  std::lock_guard lock(mutex_);
  if (!families_.count(id)) return false;
  const nlohmann::json event = {{"event", "deleted"}, {"id", id}, {"time", batch::UtcNow()}};
  Append(event);
  Apply(event);
  std::error_code ec;
  fs::remove_all(FamilyFolder(id), ec);
  return true;
}

std::optional<FamilyRecord> FamilyStore::Find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = families_.find(id);
  if (it == families_.end()) return std::nullopt;
  return it->second;
}

std::vector<FamilyRecord> FamilyStore::List() const {
  std::lock_guard lock(mutex_);
  std::vector<FamilyRecord> list;
  for (const std::string& id : order_) list.push_back(families_.at(id));
  return list;
}

}  // namespace svg360::serve
