// The library of `svg360 serve`: every family the server made, kept in DATA so that it survives
// restarts. Each family is a folder DATA/families/ID/ with its input (input/NAME.svg) and one
// family folder per revision (r0001/, r0002/, ...: outputs of `svg360 run` and `svg360 edit`).
// What happened is appended to a ledger, DATA/serve.jsonl, one JSON line per event, written and
// fsync'ed before it is acted on, so a server killed at any moment (kill -9 included) restarts
// with every finished revision and marks the runs it did not finish failed (issue 38 §2).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace svg360::serve {

enum class FamilyStatus { kQueued, kRunning, kDone, kFailed };
std::string ToString(FamilyStatus status);

// One family as the API shows it.
struct FamilyRecord {
  std::string id;          // made by the server: 16 lowercase hex digits
  std::string name;        // the input's file name (sanitized)
  std::string created;     // UTC, ISO 8601
  FamilyStatus status = FamilyStatus::kQueued;
  std::string message;     // the last failure's one-line message ("" when none)
  std::vector<int> revisions;  // finished revisions, oldest first; the last is served
  int next_revision = 1;       // the number the next job writes
  int pending = 0;             // jobs queued or running for it
  nlohmann::json edits = nlohmann::json::array();  // the edits of the finished revisions, in order
  int revision() const { return revisions.empty() ? 0 : revisions.back(); }
};

class FamilyStore {
 public:
  // Opens DATA (created when missing): replays the ledger, marks what was queued or running when
  // the last server stopped as failed (appending why), and removes the folders no finished
  // revision owns (a killed child's partial output).
  explicit FamilyStore(std::filesystem::path data);

  const std::filesystem::path& data() const { return data_; }
  std::filesystem::path FamilyFolder(const std::string& id) const { return data_ / "families" / id; }
  std::filesystem::path RevisionFolder(const std::string& id, int revision) const;
  std::filesystem::path InputFile(const std::string& id) const;

  // A new family holding `svg` (already checked) as input/NAME; returns its record.
  FamilyRecord Create(const std::string& name, const std::string& svg);
  // A job for the family: returns the revision it will write. `edit` is the request (or null).
  int Queue(const std::string& id, const nlohmann::json& edit);
  void Started(const std::string& id, int revision);
  void Finished(const std::string& id, int revision, double seconds);
  void Failed(const std::string& id, int revision, const std::string& message);
  // Goes back to the revision before the current one; false when there is none.
  bool Undo(const std::string& id);
  bool Delete(const std::string& id);

  std::optional<FamilyRecord> Find(const std::string& id) const;
  std::vector<FamilyRecord> List() const;  // oldest first

 private:
  void Append(const nlohmann::json& event);  // the ledger line, then fsync
  void Apply(const nlohmann::json& event);   // the event on the in-memory records
  void RecoverAfterRestart();

  std::filesystem::path data_;
  mutable std::mutex mutex_;
  std::map<std::string, FamilyRecord> families_;
  std::vector<std::string> order_;  // ids, oldest first
  std::map<std::string, std::map<int, nlohmann::json>> open_jobs_;  // id -> revision -> its edit, queued or running
  int ledger_fd_ = -1;
};

// A file name a request may give an upload: letters, digits, '.', '-', '_' kept, the rest '_';
// ends in .svg; "drawing.svg" when nothing is left.
std::string SanitizeUploadName(const std::string& name);

}  // namespace svg360::serve
