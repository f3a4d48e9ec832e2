// Set-up shared by the fuzz targets whose readers take files: logging off, and a folder of this
// process's own for the input file and what it may reference.
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace svg360::fuzz {

// /tmp/svg360_fuzz_NAME_PID, created; spdlog silenced (the readers warn on every odd file).
inline std::filesystem::path QuietFolder(const std::string& name) {
  spdlog::set_level(spdlog::level::off);
  const std::filesystem::path dir = "/tmp/svg360_fuzz_" + name + "_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace svg360::fuzz
