// libFuzzer target: the OBJ reader (`--lifter mesh:FILE.obj`). Any bytes either read into a mesh
// whose faces, materials and per-vertex arrays are consistent and finite, or are refused with
// InputError. A material library `m.mtl` lies beside the file, so `mtllib m.mtl` reaches the
// material code.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "mesh_checks.h"
#include "fuzz_folder.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = svg360::fuzz::QuietFolder("obj");
    std::ofstream(d / "m.mtl") << "newmtl red\nKd 1 0 0\nd 1\nnewmtl half\nKd 0 0.5 1\nd 0.5\n";
    return d;
  }();
  const std::filesystem::path path = dir / "model.obj";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    svg360::fuzz::CheckMesh(svg360::ReadMeshAsset(path));
  } catch (const svg360::InputError&) {
  }
  return 0;
}
