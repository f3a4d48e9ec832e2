// libFuzzer target: the Gaussian PLY reader. Any bytes either read into a cloud whose every
// value is finite, with unit rotations and opacities in [0, 1], or are refused with InputError.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "svg360/import/gaussian_ply_reader.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = (spdlog::set_level(spdlog::level::off), true);
  (void)quiet;
  // The reader takes a path (it checks the file's size against the header's claims).
  static const std::string path = "/tmp/svg360_fuzz_ply_" + std::to_string(getpid()) + ".ply";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    const svg360::GaussianCloud g = svg360::ReadGaussianPly(path, svg360::PlyAxes::kDetect);
    if (g.size() == 0 || g.sh.size() != g.size() * size_t(g.ShCount())) __builtin_trap();
    for (size_t i = 0; i < g.size(); ++i) {
      if (!g.positions[i].allFinite() || !g.scales[i].allFinite() || !(g.opacities[i] >= 0 && g.opacities[i] <= 1)) __builtin_trap();
      if (std::abs(g.rotations[i].norm() - 1.f) > 1e-3f) __builtin_trap();
    }
  } catch (const svg360::InputError&) {
  }
  return 0;
}
