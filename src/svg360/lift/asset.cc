#include "svg360/lift/asset.h"

#include <algorithm>
#include <unordered_map>

namespace svg360 {

int64_t Mesh::CountNonManifoldEdges() const {
  std::unordered_map<uint64_t, int> uses;
  uses.reserve(faces.size() * 3);
  for (const Eigen::Vector3i& f : faces) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = f[k], b = f[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      uses[(uint64_t(a) << 32) | b]++;
    }
  }
  return std::count_if(uses.begin(), uses.end(), [](const auto& kv) { return kv.second != 2; });
}

}  // namespace svg360
