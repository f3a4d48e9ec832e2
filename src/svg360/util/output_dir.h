// Atomic output folders: a run writes into a temporary folder beside the target and renames it
// into place only when everything succeeded, so an error or Ctrl-C never leaves a half-written
// output, and an existing output folder stays intact unless the new one is complete.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace svg360 {

class AtomicOutputDir {
 public:
  // Prepares `<parent of target>/.<name>.tmp-<pid>`. Throws InputError when `target` exists and
  // `force` is false, or when the parent folder cannot be created.
  AtomicOutputDir(std::filesystem::path target, bool force);
  ~AtomicOutputDir();  // removes the temporary folder unless Commit() succeeded
  AtomicOutputDir(const AtomicOutputDir&) = delete;
  AtomicOutputDir& operator=(const AtomicOutputDir&) = delete;

  // Where the run writes its files.
  const std::filesystem::path& path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }

  // Moves the temporary folder to the target (replacing an old target when `force`).
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool force_;
  bool committed_ = false;
};

// Replaces `path` with `contents` atomically (write to a sibling temp file, then rename).
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

// Writes `contents` to `path` (replacing it). Throws std::runtime_error naming the file when it
// cannot be written completely (a full disk shows at the flush).
void WriteFile(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file, refusing files larger than `max_bytes`. Throws InputError naming the file.
std::string ReadFileLimited(const std::filesystem::path& path, size_t max_bytes);

}  // namespace svg360
