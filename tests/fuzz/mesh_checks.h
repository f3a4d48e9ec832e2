// What every mesh the readers accept must satisfy, shared by the glTF and OBJ fuzz targets.
#pragma once

#include "svg360/import/import.h"

namespace svg360::fuzz {

// Traps unless faces index existing vertices, every face has a material that exists, and the
// per-vertex arrays match the positions (texcoords always, colours when present).
inline void CheckMesh(const Asset3D& asset) {
  const Mesh& m = asset.mesh;
  if (m.faces.empty() || m.face_material.size() != m.faces.size()) __builtin_trap();
  if (m.texcoords.size() != m.positions.size()) __builtin_trap();
  if (!m.colors.empty() && m.colors.size() != m.positions.size()) __builtin_trap();
  for (const Eigen::Vector3i& f : m.faces)
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || size_t(f[k]) >= m.positions.size()) __builtin_trap();
  for (int material : m.face_material)
    if (material < 0 || size_t(material) >= asset.materials.size()) __builtin_trap();
  for (const Eigen::Vector3f& p : m.positions)
    if (!p.allFinite()) __builtin_trap();
}

}  // namespace svg360::fuzz
