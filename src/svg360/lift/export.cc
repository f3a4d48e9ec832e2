#include "svg360/lift/export.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>

#include "svg360/util/error.h"

namespace svg360 {

namespace {

struct TexelSample {
  cv::Vec4b rgba;
  int label;
};

TexelSample SampleTexture(const BodyTexture& tex, bool back, const Eigen::Vector2f& uv) {
  const int x = std::clamp(int(std::floor(uv.x())) - tex.roi.x, 0, tex.roi.width - 1);
  const int y = std::clamp(int(std::floor(uv.y())) - tex.roi.y, 0, tex.roi.height - 1);
  const cv::Mat& rgba = back ? tex.back_rgba : tex.front_rgba;
  const cv::Mat& labels = back ? tex.back_labels : tex.front_labels;
  return {rgba.at<cv::Vec4b>(y, x), labels.at<uint16_t>(y, x)};
}

}  // namespace

void ExportMesh(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path) {
  if (path.extension() != ".obj") {
    throw InputError(path.string() + ": --export-mesh supports .obj (with a .mtl beside it)");
  }
  std::filesystem::path mtl_path = path;
  mtl_path.replace_extension(".mtl");
  std::ofstream mtl(mtl_path), obj(path);
  if (!mtl || !obj) throw InputError(path.string() + ": cannot write");
  const Mesh& mesh = asset.mesh;
  obj << "# svg360 lifted asset: one object per body, faces grouped by the part their centre shows\n";
  obj << "mtllib " << mtl_path.filename().string() << "\n";
  for (const auto& p : mesh.positions) obj << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  // Faces grouped by the part (body or decal) the texture shows at the face centroid.
  std::map<int, std::vector<size_t>> by_part;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector2f c = (mesh.uvs[face[0]] + mesh.uvs[face[1]] + mesh.uvs[face[2]]) / 3.f;
    by_part[SampleTexture(asset.bodies[mesh.face_body[f]], mesh.face_back[f], c).label].push_back(f);
  }
  for (const auto& [label, faces] : by_part) {
    const Part& part = drawing.parts.at(label - 1);
    mtl << "newmtl part-" << part.id << "\nKd " << part.color.r / 255.0 << " " << part.color.g / 255.0 << " "
        << part.color.b / 255.0 << "\nd " << part.opacity << "\n";
    obj << "o part-" << part.id << "\nusemtl part-" << part.id << "\n";
    for (size_t f : faces) {
      const Eigen::Vector3i& face = mesh.faces[f];
      obj << "f " << face[0] + 1 << " " << face[1] + 1 << " " << face[2] + 1 << "\n";
    }
  }
}

void ExportGaussiansPly(const Asset3D& asset, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot write");
  const Mesh& mesh = asset.mesh;
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << mesh.faces.size() << "\n";
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0",
                           "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"}) {
    out << "property float " << name << "\n";
  }
  out << "property int part\nend_header\n";
  constexpr float kC0 = 0.28209479177387814f;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector3f a = mesh.positions[face[0]], b = mesh.positions[face[1]], c = mesh.positions[face[2]];
    const Eigen::Vector3f centre = (a + b + c) / 3.f;
    Eigen::Vector3f normal = (b - a).cross(c - a);
    const float area2 = normal.norm();
    normal = area2 > 0 ? Eigen::Vector3f(normal / area2) : Eigen::Vector3f::UnitZ();
    const Eigen::Vector2f uv = (mesh.uvs[face[0]] + mesh.uvs[face[1]] + mesh.uvs[face[2]]) / 3.f;
    const TexelSample s = SampleTexture(asset.bodies[mesh.face_body[f]], mesh.face_back[f], uv);
    // Flat disc along the face: in-plane radius from the face size, thin along the normal.
    const float radius = std::max(1e-4f, std::sqrt(area2 / 2.f) * 0.6f);
    const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), normal);
    const float opacity = 0.99f;
    const float values[17] = {centre.x(), centre.y(), centre.z(), normal.x(), normal.y(), normal.z(),
                              (s.rgba[0] / 255.f - 0.5f) / kC0, (s.rgba[1] / 255.f - 0.5f) / kC0,
                              (s.rgba[2] / 255.f - 0.5f) / kC0, std::log(opacity / (1 - opacity)),
                              std::log(radius), std::log(radius), std::log(radius * 0.05f),
                              q.w(), q.x(), q.y(), q.z()};
    out.write(reinterpret_cast<const char*>(values), sizeof values);
    const int32_t part = s.label;
    out.write(reinterpret_cast<const char*>(&part), sizeof part);
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace svg360
