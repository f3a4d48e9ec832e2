// The work of `svg360 serve`: every run and edit is a child process of the same svg360 binary
// (batch's isolation: its own process group, a wall-clock and an address-space limit, killed
// with the server), at most `jobs` at once, the rest queued in order; a family's jobs run one
// after another, each from the revision the one before it left (issue 38 §2).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "svg360/batch/child.h"
#include "svg360/serve/store.h"

namespace svg360::serve {

// Server-sent events: what changed, numbered, the last few hundred kept for late readers.
class EventHub {
 public:
  void Publish(const nlohmann::json& event);
  // The events after number `after` (waits up to `wait` for one); `after` moves to the last.
  std::vector<std::string> Next(int64_t& after, std::chrono::milliseconds wait);
  int64_t Last() const;
  void Close();  // wakes every reader for good (the server is stopping)
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<int64_t, std::string>> recent_;
  int64_t last_ = 0;
  bool closed_ = false;
};

struct Job {
  std::string family;
  int revision = 0;
  nlohmann::json edit;  // null: the family's first run
};

struct JobSettings {
  std::string executable;           // the svg360 binary the children run
  std::vector<std::string> run_flags;  // given to every first run (e.g. --size=512)
  int jobs = 2;                     // children at once
  int threads_per_job = 0;          // --threads of each child, 0 = all cores
  batch::ChildLimits limits;        // per child
};

// The `svg360 edit` arguments of an edit request, after `svg360 edit FOLDER`. The request was
// checked by CheckEdit.
std::vector<std::string> EditArguments(const nlohmann::json& edit);
// InputError unless `edit` is one of the API's edits of a part `manifest` lists.
void CheckEdit(const nlohmann::json& edit, const nlohmann::json& manifest);

class JobRunner {
 public:
  JobRunner(FamilyStore& store, EventHub& events, JobSettings settings);
  ~JobRunner();  // stops the workers; running children are killed
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  void Submit(Job job);
  size_t queued() const;

 private:
  void Work();
  bool TakeNext(Job& job);  // false when stopping
  void Run(const Job& job);
  std::vector<std::string> Arguments(const Job& job, const std::filesystem::path& folder) const;

  FamilyStore& store_;
  EventHub& events_;
  JobSettings settings_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  std::vector<std::string> busy_;  // families with a job running
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> workers_;
};

// The API's view of a family (GET /api/families/ID), with its current manifest when it has one.
nlohmann::json FamilyJson(const FamilyStore& store, const FamilyRecord& record, bool with_manifest);

}  // namespace svg360::serve
