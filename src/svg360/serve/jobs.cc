#include "svg360/serve/jobs.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>

#include "svg360/color/color.h"
#include "svg360/util/error.h"
#include "svg360/util/output_dir.h"

namespace svg360::serve {

namespace fs = std::filesystem;

void EventHub::Publish(const nlohmann::json& event) {
  std::lock_guard lock(mutex_);
  ++last_;
  recent_.emplace_back(last_, event.dump());
  while (recent_.size() > 512) recent_.pop_front();
  changed_.notify_all();
}

std::vector<std::string> EventHub::Next(int64_t& after, std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, wait, [&] { return closed_ || last_ > after; });
  std::vector<std::string> out;
  for (const auto& [number, text] : recent_)
    if (number > after) out.push_back(text);
  after = last_;
  return out;
}

int64_t EventHub::Last() const {
  std::lock_guard lock(mutex_);
  return last_;
}

void EventHub::Close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  changed_.notify_all();
}

bool EventHub::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

namespace {

const char* const kShapes[] = {"auto", "inflate", "revolve", "extrude", "round"};

// svg360's one-line message from what a child wrote on stderr ("svg360: error: ..."), or what
// became of it.
std::string ChildMessage(const batch::ChildOutcome& outcome, const batch::ChildLimits& limits) {
  if (outcome.timed_out) return "took longer than " + std::to_string(int(limits.timeout_seconds)) + " s (the limit)";
  const std::string prefix = "svg360: error: ";
  std::string message;
  size_t start = 0;
  const std::string& tail = outcome.stderr_tail;
  while (start < tail.size()) {
    size_t end = tail.find('\n', start);
    if (end == std::string::npos) end = tail.size();
    const std::string line = tail.substr(start, end - start);
    if (line.rfind(prefix, 0) == 0) message = line.substr(prefix.size());
    start = end + 1;
  }
  if (!message.empty()) return message;
  if (outcome.signal != 0)
    return "killed by signal " + std::to_string(outcome.signal) + " (over the memory limit or a crash)";
  return "svg360 exited with code " + std::to_string(outcome.exit_code);
}

// The last progress line of a child's stderr ("svg360: info: render + vectorize + refine: views:
// 19/51"), at most every 0.25 s and only when it changed.
class ProgressRelay {
 public:
  std::optional<std::string> Next(const std::string& stderr_tail) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return std::nullopt;
    const std::string prefix = "svg360: info: ";
    const size_t end = stderr_tail.rfind('\n');
    if (end == std::string::npos) return std::nullopt;
    const size_t start = stderr_tail.rfind(prefix, end);
    if (start == std::string::npos) return std::nullopt;
    std::string line = stderr_tail.substr(start + prefix.size(), end - start - prefix.size());
    if (line.rfind("wrote ", 0) == 0) line = "writing the family's files";  // (no server paths in events)
    if (line.size() > 160) line = line.substr(0, 157) + "...";
    if (line == sent_) return std::nullopt;
    last_ = now;
    sent_ = line;
    return line;
  }

 private:
  std::chrono::steady_clock::time_point last_{};
  std::string sent_;
};

}  // namespace

void CheckEdit(const nlohmann::json& edit, const nlohmann::json& manifest) {
  if (!edit.is_object() || !edit.contains("part") || !edit["part"].is_string())
    throw InputError("an edit is a JSON object with \"part\" (a part id) and one change");
  const std::string part = edit["part"];
  const auto parts = manifest.value("parts", nlohmann::json::array());
  const auto it = std::find_if(parts.begin(), parts.end(), [&](const nlohmann::json& p) { return p.value("id", "") == part; });
  if (it == parts.end()) throw InputError("no part with id '" + part + "' in this family");
  if (edit.size() != 2) throw InputError("an edit changes one thing: depth, shape, flat, fill, remove or name");
  if (edit.contains("depth")) {
    if (!edit["depth"].is_number() || !(edit["depth"].get<double>() > 0 && edit["depth"].get<double>() <= 8))
      throw InputError("depth must be a number in (0, 8]");
    if (it->value("role", "") != "body")
      throw InputError("part '" + part + "' is painted on another part (a sticker): change that part's depth");
  } else if (edit.contains("shape")) {
    if (!edit["shape"].is_string() || std::none_of(std::begin(kShapes), std::end(kShapes), [&](const char* s) { return edit["shape"] == s; }))
      throw InputError("shape must be auto, inflate, revolve, extrude or round");
  } else if (edit.contains("flat")) {
    if (!edit["flat"].is_boolean()) throw InputError("flat must be true or false");
  } else if (edit.contains("fill")) {
    const auto colour = edit["fill"].is_string() ? ParseCssColor(edit["fill"].get<std::string>()) : std::nullopt;
    if (!colour || colour->alpha < 1) throw InputError("fill must be an opaque CSS colour");
  } else if (edit.contains("remove")) {
    if (edit["remove"] != true) throw InputError("remove must be true");
  } else if (edit.contains("name")) {
    if (!edit["name"].is_string() || edit["name"].get<std::string>().empty() || edit["name"].get<std::string>().size() > 200)
      throw InputError("name must be 1 to 200 characters");
  } else {
    throw InputError("an edit changes depth, shape, flat, fill, remove or name");
  }
}

std::vector<std::string> EditArguments(const nlohmann::json& edit) {
  std::vector<std::string> args = {"--part", edit.at("part").get<std::string>()};
  if (edit.contains("depth")) {
    char number[32];
    std::snprintf(number, sizeof number, "%.4g", edit["depth"].get<double>());
    args.insert(args.end(), {"--depth", number});
  } else if (edit.contains("shape")) {
    args.insert(args.end(), {"--shape", edit["shape"].get<std::string>()});
  } else if (edit.contains("flat")) {
    args.push_back(edit["flat"].get<bool>() ? "--flat" : "--unflat");
  } else if (edit.contains("fill")) {
    args.insert(args.end(), {"--fill", edit["fill"].get<std::string>()});
  } else if (edit.contains("remove")) {
    args.push_back("--remove");
  } else if (edit.contains("name")) {
    args.insert(args.end(), {"--rename", edit["name"].get<std::string>()});
  }
  return args;
}

JobRunner::JobRunner(FamilyStore& store, EventHub& events, JobSettings settings)
    : store_(store), events_(events), settings_(std::move(settings)) {
  for (int i = 0; i < std::max(1, settings_.jobs); ++i) workers_.emplace_back([this] { Work(); });
}

JobRunner::~JobRunner() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    // Queued jobs are not run: the ledger says why.
    for (const Job& job : queue_) store_.Failed(job.family, job.revision, "the server stopped before this run started; upload or edit again");
    queue_.clear();
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void JobRunner::Submit(Job job) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
}

size_t JobRunner::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

bool JobRunner::TakeNext(Job& job) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stopping_) return false;
    // The first queued job of a family that has none running (a family's edits build on each other).
    const auto it = std::find_if(queue_.begin(), queue_.end(), [&](const Job& j) {
      return std::find(busy_.begin(), busy_.end(), j.family) == busy_.end();
    });
    if (it != queue_.end()) {
      job = *it;
      queue_.erase(it);
      busy_.push_back(job.family);
      return true;
    }
    wake_.wait(lock);
  }
}

void JobRunner::Work() {
  Job job;
  while (TakeNext(job)) {
    try {
      Run(job);
    } catch (const std::exception& e) {
      spdlog::error("serve: family {} revision {}: {}", job.family, job.revision, e.what());
      store_.Failed(job.family, job.revision, e.what());
    }
    {
      std::lock_guard lock(mutex_);
      busy_.erase(std::find(busy_.begin(), busy_.end(), job.family));
    }
    wake_.notify_all();
    if (const auto record = store_.Find(job.family)) events_.Publish(FamilyJson(store_, *record, false));
  }
}

std::vector<std::string> JobRunner::Arguments(const Job& job, const fs::path& folder) const {
  std::vector<std::string> args = {settings_.executable, "-v"};  // -v: progress on stderr, relayed as events
  if (job.edit.is_null()) {
    args.insert(args.end(), {"run", store_.InputFile(job.family).string(), "-o", folder.string(), "--force"});
    args.insert(args.end(), settings_.run_flags.begin(), settings_.run_flags.end());
  } else {
    args.insert(args.end(), {"edit", folder.string()});
    const std::vector<std::string> edit = EditArguments(job.edit);
    args.insert(args.end(), edit.begin(), edit.end());
  }
  if (settings_.threads_per_job > 0) args.insert(args.end(), {"--threads", std::to_string(settings_.threads_per_job)});
  return args;
}

void JobRunner::Run(const Job& job) {
  const auto record = store_.Find(job.family);
  if (!record) return;  // deleted while queued
  const fs::path folder = store_.RevisionFolder(job.family, job.revision);
  std::error_code ec;
  fs::remove_all(folder, ec);
  if (!job.edit.is_null()) {
    // An edit starts from a copy of the revision served now (which keeps serving meanwhile).
    if (record->revision() == 0) {
      store_.Failed(job.family, job.revision, "the family has no views to edit (its first run failed)");
      return;
    }
    fs::copy(store_.RevisionFolder(job.family, record->revision()), folder, fs::copy_options::recursive);
  }
  store_.Started(job.family, job.revision);
  events_.Publish(FamilyJson(store_, *store_.Find(job.family), false));
  batch::ChildProcess child(Arguments(job, folder), settings_.limits);
  ProgressRelay progress;
  while (!child.Poll()) {
    if (const auto line = progress.Next(child.outcome().stderr_tail)) {  // the child's -v progress, live
      nlohmann::json event = FamilyJson(store_, *record, false);
      event["status"] = "running";
      event["progress"] = *line;
      events_.Publish(event);
    }
    if (stopping_) {  // the server is stopping: the run is given up, and said so in the ledger
      child.Stop(2);
      store_.Failed(job.family, job.revision, "the server stopped during this run; upload or edit again");
      return;
    }
    child.DrainStderr();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const batch::ChildOutcome& outcome = child.outcome();
  if (outcome.exit_code == 0 && fs::exists(folder / "manifest.json")) {
    store_.Finished(job.family, job.revision, outcome.seconds);
  } else {
    store_.Failed(job.family, job.revision, ChildMessage(outcome, settings_.limits));
  }
  if (!store_.Find(job.family)) fs::remove_all(store_.FamilyFolder(job.family), ec);  // deleted meanwhile
}

nlohmann::json FamilyJson(const FamilyStore& store, const FamilyRecord& record, bool with_manifest) {
  nlohmann::json j = {{"id", record.id},         {"name", record.name},
                      {"status", ToString(record.status)}, {"message", record.message},
                      {"revision", record.revision()},     {"revisions", record.revisions.size()},
                      {"pending", record.pending},         {"created", record.created},
                      {"edits", record.edits}};
  if (with_manifest) {
    j["manifest"] = nullptr;
    if (record.revision() > 0) {
      const fs::path path = store.RevisionFolder(record.id, record.revision()) / "manifest.json";
      std::error_code ec;
      if (fs::exists(path, ec)) {  // an undo may just have removed it
        const nlohmann::json manifest = nlohmann::json::parse(ReadFileLimited(path, size_t{64} << 20), nullptr, false);
        if (!manifest.is_discarded()) j["manifest"] = manifest;
      }
    }
  }
  return j;
}

}  // namespace svg360::serve
