#include "svg360/lift/gaussian_ply.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "svg360/util/error.h"

namespace svg360 {

void WriteGaussianPly(const GaussianCloud& g, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write");
  const int sh_count = g.ShCount(), rest = 3 * (sh_count - 1);
  out << "ply\nformat binary_little_endian 1.0\ncomment svg360 object axes: x right, y up, z toward the viewer\n"
      << "element vertex " << g.size() << "\n";
  std::vector<std::string> names = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
  for (int k = 0; k < rest; ++k) names.push_back("f_rest_" + std::to_string(k));
  for (const char* name : {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"}) names.push_back(name);
  for (const std::string& name : names) out << "property float " << name << "\n";
  const bool labels = !g.labels.empty();
  if (labels) out << "property int part\n";
  out << "end_header\n";
  // Positions are in object axes; the SH coefficients are in g.sh_frame, which a reader
  // takes to be the file's axes. Rotating SH of degree > 0 is not implemented, so such a cloud
  // is only written in its own frame.
  if (g.sh_degree > 0 && !g.sh_frame.isIdentity(1e-6f)) {
    throw std::logic_error("WriteGaussianPly: SH of degree > 0 in a rotated frame cannot be written");
  }
  std::vector<float> row(names.size());
  for (size_t i = 0; i < g.size(); ++i) {
    size_t k = 0;
    for (int a = 0; a < 3; ++a) row[k++] = g.positions[i][a];
    for (int a = 0; a < 3; ++a) row[k++] = 0.f;
    for (int ch = 0; ch < 3; ++ch) row[k++] = g.sh[i * sh_count][ch];
    for (int ch = 0; ch < 3; ++ch)
      for (int c = 1; c < sh_count; ++c) row[k++] = g.sh[i * sh_count + c][ch];
    const float o = std::clamp(g.opacities[i], 1e-6f, 1.f - 1e-6f);
    row[k++] = std::log(o / (1.f - o));
    for (int a = 0; a < 3; ++a) row[k++] = std::log(std::max(g.scales[i][a], 1e-12f));
    const Eigen::Quaternionf& q = g.rotations[i];
    row[k++] = q.w(), row[k++] = q.x(), row[k++] = q.y(), row[k++] = q.z();
    out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
    if (labels) {
      const int32_t part = g.labels[i];
      out.write(reinterpret_cast<const char*>(&part), sizeof part);
    }
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace svg360
