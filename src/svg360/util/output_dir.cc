#include "svg360/util/output_dir.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <system_error>

#include "svg360/util/error.h"

namespace fs = std::filesystem;

namespace svg360 {

AtomicOutputDir::AtomicOutputDir(fs::path target, bool force)
    : target_(std::move(target)), force_(force) {
  if (target_.empty()) throw InputError("output folder: empty path");
  target_ = fs::absolute(target_).lexically_normal();
  if (target_.filename().empty()) target_ = target_.parent_path();
  std::error_code ec;
  if (fs::exists(target_, ec) && !force_) {
    throw InputError(target_.string() + ": output folder exists (use --force to replace it)");
  }
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec)) {
    throw InputError(target_.string() + ": exists and is not a folder");
  }
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string() + ": cannot create folder: " + ec.message());
  temp_ = parent / ("." + target_.filename().string() + ".tmp-" + std::to_string(getpid()));
  fs::remove_all(temp_, ec);
  fs::create_directory(temp_, ec);
  if (ec) throw InputError(temp_.string() + ": cannot create folder: " + ec.message());
}

AtomicOutputDir::~AtomicOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicOutputDir::Commit() {
  std::error_code ec;
  fs::path backup;
  if (fs::exists(target_, ec)) {
    CheckInvariant(force_, "Commit over an existing folder without force");
    backup = temp_.string() + ".old";
    fs::remove_all(backup, ec);
    fs::rename(target_, backup, ec);
    if (ec) throw std::runtime_error("cannot move old " + target_.string() + ": " + ec.message());
  }
  fs::rename(temp_, target_, ec);
  if (ec) {
    if (!backup.empty()) fs::rename(backup, target_, ec);
    throw std::runtime_error("cannot rename output into " + target_.string() + ": " + ec.message());
  }
  committed_ = true;
  if (!backup.empty()) fs::remove_all(backup, ec);
}

void WriteFileAtomic(const fs::path& path, const std::string& contents) {
  const fs::path temp = path.string() + ".tmp-" + std::to_string(getpid());
  std::error_code ec;
  try {
    WriteFile(temp, contents);  // checked at the flush, so a full disk shows here
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw std::runtime_error("cannot rename into " + path.string());
  }
}

void WriteFile(const fs::path& path, std::string_view contents) {
  std::ofstream out(path, std::ios::binary);
  out.write(contents.data(), std::streamsize(contents.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

std::string ReadFileLimited(const fs::path& path, size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path.string() + ": is a folder, not a file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string() + ": cannot read: " + ec.message());
  if (size > max_bytes) {
    throw InputError(path.string() + ": file is " + std::to_string(size) + " bytes, over the limit of " +
                     std::to_string(max_bytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace svg360
