#include "svg360/lift/export.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <tiny_gltf.h>

#include "svg360/lift/gaussian_ply.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"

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

// The part (body or decal) each face shows at its centroid, faces grouped by it.
std::map<int, std::vector<size_t>> FacesByPart(const Asset3D& asset) {
  const Mesh& mesh = asset.mesh;
  std::map<int, std::vector<size_t>> by_part;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector2f c = (mesh.uvs[face[0]] + mesh.uvs[face[1]] + mesh.uvs[face[2]]) / 3.f;
    by_part[SampleTexture(asset.bodies[mesh.face_body[f]], mesh.face_back[f], c).label].push_back(f);
  }
  return by_part;
}

void ExportObj(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path) {
  std::filesystem::path mtl_path = path;
  mtl_path.replace_extension(".mtl");
  std::ofstream mtl(mtl_path), obj(path);
  if (!mtl || !obj) throw InputError(path.string() + ": cannot write");
  const Mesh& mesh = asset.mesh;
  obj << "# svg360 lifted asset: one object per body, faces grouped by the part their centre shows\n";
  obj << "mtllib " << mtl_path.filename().string() << "\n";
  for (const auto& p : mesh.positions) obj << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& [label, faces] : FacesByPart(asset)) {
    const Part& part = drawing.parts.at(label - 1);
    mtl << "newmtl part-" << part.id << "\nKd " << part.color.r / 255.0 << " " << part.color.g / 255.0 << " "
        << part.color.b / 255.0 << "\nd " << part.opacity << "\n";
    obj << "o part-" << part.id << "\nusemtl part-" << part.id << "\n";
    for (size_t f : faces) {
      const Eigen::Vector3i& face = mesh.faces[f];
      obj << "f " << face[0] + 1 << " " << face[1] + 1 << " " << face[2] + 1 << "\n";
    }
  }
  if (!obj || !mtl) throw std::runtime_error("cannot write " + path.string());
}

// Every body's front and back texture packed in rows (2 px apart) into one RGBA atlas;
// origin[2 * body + back] is where each landed.
cv::Mat PackAtlas(const Asset3D& asset, std::vector<cv::Point>& origin) {
  int64_t area = 0;
  int widest = 1;
  for (const BodyTexture& b : asset.bodies) {
    area += 2 * int64_t(b.roi.width + 2) * (b.roi.height + 2);
    widest = std::max(widest, b.roi.width + 2);
  }
  const int width = std::max(widest, int(std::ceil(std::sqrt(double(area)) * 1.2)));
  origin.assign(asset.bodies.size() * 2, {0, 0});
  int x = 0, y = 0, row = 0;
  for (size_t i = 0; i < origin.size(); ++i) {
    const cv::Rect roi = asset.bodies[i / 2].roi;
    if (x + roi.width + 2 > width) x = 0, y += row, row = 0;
    origin[i] = {x + 1, y + 1};
    x += roi.width + 2;
    row = std::max(row, roi.height + 2);
  }
  cv::Mat atlas(y + row, width, CV_8UC4, cv::Scalar::all(0));
  for (size_t i = 0; i < origin.size(); ++i) {
    const BodyTexture& b = asset.bodies[i / 2];
    const cv::Mat& tex = i % 2 ? b.back_rgba : b.front_rgba;
    tex.copyTo(atlas(cv::Rect(origin[i], tex.size())));
  }
  return atlas;
}

template <typename T>
int AddAccessor(tinygltf::Model& model, std::vector<unsigned char>& bin, const std::vector<T>& data, int component,
                int type, int target, std::vector<double> min = {}, std::vector<double> max = {}) {
  while (bin.size() % 4) bin.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = bin.size();
  view.byteLength = data.size() * sizeof(T);
  view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  bin.insert(bin.end(), bytes, bytes + view.byteLength);
  model.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = int(model.bufferViews.size()) - 1;
  accessor.componentType = component;
  accessor.type = type;
  accessor.count = type == TINYGLTF_TYPE_SCALAR ? data.size() : data.size() / (type == TINYGLTF_TYPE_VEC2 ? 2 : 3);
  accessor.minValues = min;
  accessor.maxValues = max;
  model.accessors.push_back(accessor);
  return int(model.accessors.size()) - 1;
}

void ExportGlb(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path) {
  const Mesh& mesh = asset.mesh;
  std::vector<cv::Point> origin;
  const cv::Mat atlas = PackAtlas(asset, origin);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "svg360";
  std::vector<unsigned char> bin;

  // The atlas as an embedded PNG, sampled nearest so that texels come back exactly.
  const std::vector<unsigned char> png = EncodePng(atlas);
  tinygltf::BufferView png_view;
  png_view.buffer = 0;
  png_view.byteOffset = 0;
  png_view.byteLength = png.size();
  bin = png;
  model.bufferViews.push_back(png_view);
  tinygltf::Image image;
  image.bufferView = 0;
  image.mimeType = "image/png";
  model.images.push_back(image);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_NEAREST;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_NEAREST;
  model.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.source = 0;
  texture.sampler = 0;
  model.textures.push_back(texture);

  // Vertices: one per (mesh vertex, body, side), since each side has its own atlas place.
  std::map<std::tuple<int, int, int>, uint32_t> index_of;
  std::vector<float> positions, texcoords;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  auto vertex = [&](int v, size_t f) {
    const int body = mesh.face_body[f], back = mesh.face_back[f];
    const auto [it, added] = index_of.emplace(std::make_tuple(v, body, back), uint32_t(positions.size() / 3));
    if (added) {
      const Eigen::Vector3f& p = mesh.positions[v];
      positions.insert(positions.end(), {p.x(), p.y(), p.z()});
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      const BodyTexture& b = asset.bodies[body];
      const cv::Point o = origin[2 * body + back];
      texcoords.push_back((mesh.uvs[v].x() - b.roi.x + o.x) / atlas.cols);
      texcoords.push_back((mesh.uvs[v].y() - b.roi.y + o.y) / atlas.rows);
    }
    return it->second;
  };
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name = "svg360-lifted";
  std::vector<std::vector<uint32_t>> indices;
  for (const auto& [label, faces] : FacesByPart(asset)) {
    const Part& part = drawing.parts.at(label - 1);
    tinygltf::Material material;
    material.name = "part-" + part.id;
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
    material.pbrMetallicRoughness.metallicFactor = 0;
    material.doubleSided = false;
    if (part.opacity < 0.98) material.alphaMode = "BLEND";
    model.materials.push_back(material);
    std::vector<uint32_t> idx;
    for (size_t f : faces)
      for (int k = 0; k < 3; ++k) idx.push_back(vertex(mesh.faces[f][k], f));
    indices.push_back(idx);
  }
  const int position_accessor = AddAccessor(model, bin, positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                            TINYGLTF_TARGET_ARRAY_BUFFER, {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
  const int texcoord_accessor =
      AddAccessor(model, bin, texcoords, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER);
  for (size_t m = 0; m < indices.size(); ++m) {
    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = position_accessor;
    primitive.attributes["TEXCOORD_0"] = texcoord_accessor;
    primitive.indices = AddAccessor(model, bin, indices[m], TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    primitive.material = int(m);
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    gltf_mesh.primitives.push_back(primitive);
  }
  tinygltf::Buffer buffer;
  buffer.data = bin;
  model.buffers.push_back(buffer);
  model.meshes.push_back(gltf_mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, path.string(), /*embedImages=*/false, /*embedBuffers=*/true,
                                   /*prettyPrint=*/false, /*writeBinary=*/true)) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace

void ExportMesh(const Asset3D& asset, const Drawing& drawing, const std::filesystem::path& path) {
  if (path.extension() == ".obj") return ExportObj(asset, drawing, path);
  if (path.extension() == ".glb") return ExportGlb(asset, drawing, path);
  throw InputError(path.string() + ": --export-mesh supports .obj (with a .mtl beside it) and .glb");
}

GaussianCloud GaussiansFromAsset(const Asset3D& asset, size_t target_count) {
  const Mesh& mesh = asset.mesh;
  CheckOption(target_count >= 1, "Gaussian count", "must be at least 1");
  double total_area = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    total_area += 0.5 * (mesh.positions[f[1]] - mesh.positions[f[0]]).cross(mesh.positions[f[2]] - mesh.positions[f[0]]).norm();
  }
  // Lattice step so that the surface holds about target_count discs: a triangle of area A gets
  // m^2 sub-triangles with m = sqrt(A) / step, i.e. about A / step^2 discs.
  const double step = std::sqrt(std::max(total_area, 1e-12) / double(target_count));
  GaussianCloud g;
  constexpr float kC0 = 0.28209479177387814f;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector3f a = mesh.positions[face[0]], b = mesh.positions[face[1]], c = mesh.positions[face[2]];
    Eigen::Vector3f normal = (b - a).cross(c - a);
    const float area2 = normal.norm();
    if (!(area2 > 0)) continue;
    normal /= area2;
    const double area = 0.5 * area2;
    const int m = std::clamp(int(std::round(std::sqrt(area) / step)), 1, 512);
    // Disc size from the sub-triangle's area (A / m^2 each), so the discs overlap.
    const float sigma = float(0.4 * std::sqrt(2.0 * area) / m);
    const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), normal);
    const BodyTexture& tex = asset.bodies[mesh.face_body[f]];
    auto add = [&](double u, double v) {  // barycentric weights of b and c
      const float wu = float(u / m), wv = float(v / m), wa = 1.f - wu - wv;
      const Eigen::Vector2f uv = mesh.uvs[face[0]] * wa + mesh.uvs[face[1]] * wu + mesh.uvs[face[2]] * wv;
      const TexelSample s = SampleTexture(tex, mesh.face_back[f], uv);
      g.positions.push_back(a * wa + b * wu + c * wv);
      g.scales.emplace_back(sigma, sigma, sigma * 0.1f);
      g.rotations.push_back(q);
      g.opacities.push_back(0.99f * tex.opacity);
      g.sh.emplace_back((s.rgba[0] / 255.f - 0.5f) / kC0, (s.rgba[1] / 255.f - 0.5f) / kC0, (s.rgba[2] / 255.f - 0.5f) / kC0);
      g.labels.push_back(uint16_t(s.label));
    };
    // Centroids of the m^2 sub-triangles: m(m+1)/2 upright, m(m-1)/2 upside down.
    for (int i = 0; i < m; ++i)
      for (int j = 0; i + j < m; ++j) {
        add(i + 1.0 / 3, j + 1.0 / 3);
        if (i + j < m - 1) add(i + 2.0 / 3, j + 2.0 / 3);
      }
  }
  return g;
}

void ExportGaussiansPly(const Asset3D& asset, const std::filesystem::path& path, size_t target_count) {
  WriteGaussianPly(GaussiansFromAsset(asset, target_count), path);
}

}  // namespace svg360
