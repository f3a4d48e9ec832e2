#include "svg360/serve/downloads.h"

#include <zip.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "svg360/batch/child.h"
#include "svg360/util/output_dir.h"

namespace svg360::serve {

namespace fs = std::filesystem;

namespace {

// A private scratch folder, removed with what is in it.
class Scratch {
 public:
  explicit Scratch(const fs::path& parent) {
    std::random_device random;
    path_ = parent / ("dl-" + std::to_string(random()) + std::to_string(random()));
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Runs svg360 with `args` (limits as a job's); "" or svg360's message.
std::string RunChild(const std::vector<std::string>& args) {
  batch::ChildLimits limits;
  limits.timeout_seconds = 300;
  limits.memory_bytes = int64_t{4} << 30;
  batch::ChildProcess child(args, limits);
  while (!child.Poll()) {
    child.DrainStderr();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (child.outcome().exit_code == 0) return "";
  const std::string& tail = child.outcome().stderr_tail;
  const size_t at = tail.rfind("svg360: error: ");
  return at == std::string::npos ? "svg360 failed (exit " + std::to_string(child.outcome().exit_code) + ")"
                                 : tail.substr(at + 15, tail.find('\n', at) - at - 15);
}

}  // namespace

std::string ZipFolder(const fs::path& folder, const std::string& top, const fs::path& scratch) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder))
    if (e.is_regular_file() && !e.is_symlink()) files.push_back(fs::relative(e.path(), folder));
  std::sort(files.begin(), files.end());
  const fs::path archive_path = scratch / "family.zip";
  int error = 0;
  zip_t* archive = zip_open(archive_path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!archive) throw std::runtime_error("cannot create " + archive_path.string());
  for (const fs::path& f : files) {
    zip_source_t* source = zip_source_file(archive, (folder / f).c_str(), 0, -1);
    if (!source || zip_file_add(archive, (top + "/" + f.generic_string()).c_str(), source, ZIP_FL_ENC_UTF_8) < 0) {
      if (source) zip_source_free(source);
      zip_discard(archive);
      throw std::runtime_error("cannot add " + f.string() + " to the zip");
    }
  }
  if (zip_close(archive) != 0) {
    zip_discard(archive);
    throw std::runtime_error("cannot write " + archive_path.string());
  }
  return ReadFileLimited(archive_path, size_t{1} << 30);
}

Download MakeDownload(const std::string& what, const fs::path& folder, const std::string& stem, const fs::path& scratch_parent,
                      const std::string& executable) {
  const Scratch scratch(scratch_parent);
  Download d;
  if (what == "family.zip") {
    d.bytes = ZipFolder(folder, stem, scratch.path());
    return d;
  }
  if (what == "sprites.png" || what == "sprites.json") {
    d.error = RunChild({executable, "sprites", folder.string(), "-o", (scratch.path() / "sprites.png").string()});
    if (d.error.empty()) d.bytes = ReadFileLimited(scratch.path() / what, size_t{1} << 30);
    return d;
  }
  // model.glb: the lift again from the stored input and flags.
  const nlohmann::json manifest = nlohmann::json::parse(ReadFileLimited(folder / "manifest.json", size_t{64} << 20));
  const nlohmann::json ran = nlohmann::json::parse(ReadFileLimited(folder / "options.json", size_t{16} << 20));
  std::vector<std::string> args = {executable, "run", (folder / "source" / manifest.at("input").get<std::string>()).string(),
                                   "-o", (scratch.path() / "family").string(), "--grid", "0/0",
                                   "--export-mesh", (scratch.path() / "model.glb").string()};
  for (const std::string& flag : ran.value("flags", std::vector<std::string>()))
    if (flag.rfind("--grid", 0) != 0) args.push_back(flag);
  d.error = RunChild(args);
  if (d.error.empty()) d.bytes = ReadFileLimited(scratch.path() / "model.glb", size_t{1} << 30);
  return d;
}

}  // namespace svg360::serve
