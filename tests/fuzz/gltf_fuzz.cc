// libFuzzer target: the glTF 2.0 reader (`--lifter mesh:FILE.gltf|.glb`). Any bytes either read
// into a mesh whose faces, materials and per-vertex arrays are consistent and finite, or are
// refused with InputError. Bytes starting with the GLB magic are read as .glb, others as .gltf.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "mesh_checks.h"
#include "fuzz_folder.h"
#include "svg360/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader takes a path (external URIs are resolved beside it: the folder holds nothing else).
  static const std::filesystem::path dir = svg360::fuzz::QuietFolder("gltf");
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::filesystem::path path = dir / (binary ? "model.glb" : "model.gltf");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    svg360::fuzz::CheckMesh(svg360::ReadMeshAsset(path));
  } catch (const svg360::InputError&) {
  }
  return 0;
}
