// Mesh readers for `--lifter mesh:FILE`: OBJ through tinyobjloader, glTF 2.0 / GLB through
// tinygltf. Both produce an Asset3D with an imported material per face (no bodies).
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <Eigen/Geometry>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svg360/import/import.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {

cv::Mat ToRgba(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 4) cv::cvtColor(image, out, cv::COLOR_BGRA2RGBA);
  else if (image.channels() == 3) cv::cvtColor(image, out, cv::COLOR_BGR2RGBA);
  else cv::cvtColor(image, out, cv::COLOR_GRAY2RGBA);
  if (out.depth() == CV_16U) out.convertTo(out, CV_8U, 1.0 / 257);
  return out;
}

Asset3D ReadObj(const std::filesystem::path& path, bool& ours) {
  const std::string where = path.string();
  {
    std::ifstream head(path);
    std::string first;
    std::getline(head, first);
    ours = first.rfind("# svg360", 0) == 0;
  }
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = true;
  config.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path.string(), config)) {
    std::string error = reader.Error();
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw InputError(where + ": cannot read OBJ" + (error.empty() ? "" : ": " + error));
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  const size_t vertices = attrib.vertices.size() / 3, texcoords = attrib.texcoords.size() / 2;
  Asset3D asset;
  Mesh& mesh = asset.mesh;
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    MeshMaterial material;
    material.name = m.name;
    material.base_color = {m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve};
    if (!m.diffuse_texname.empty()) {
      const std::filesystem::path texture = path.parent_path() / m.diffuse_texname;
      const cv::Mat image = cv::imread(texture.string(), cv::IMREAD_UNCHANGED);
      if (image.empty()) throw InputError(where + ": material '" + m.name + "': cannot read texture " + texture.string());
      material.texture = ToRgba(image);
    }
    asset.materials.push_back(material);
  }
  const int default_material = int(asset.materials.size());
  asset.materials.push_back({"default", {0.8f, 0.8f, 0.8f, 1.f}, {}, false, false, 0});
  const bool has_colors = attrib.colors.size() == attrib.vertices.size() &&
                          std::any_of(attrib.colors.begin(), attrib.colors.end(), [](float c) { return c != 1.f; });

  // One mesh vertex per distinct (position, texcoord) pair.
  std::map<std::pair<int, int>, int> index_of;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const auto& indices = shape.mesh.indices;
    size_t corner = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      const int n = shape.mesh.num_face_vertices[f];
      if (n != 3 || corner + 3 > indices.size()) throw InputError(where + ": face " + std::to_string(f) + " of '" + shape.name + "' is not a triangle");
      Eigen::Vector3i face;
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t& idx = indices[corner + k];
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= vertices) {
          throw InputError(where + ": face " + std::to_string(f) + " of '" + shape.name + "' uses vertex " +
                           std::to_string(idx.vertex_index + 1) + ", out of range (" + std::to_string(vertices) + " vertices)");
        }
        if (idx.texcoord_index >= 0 && size_t(idx.texcoord_index) >= texcoords) {
          throw InputError(where + ": face " + std::to_string(f) + " of '" + shape.name + "' uses texture coordinate " +
                           std::to_string(idx.texcoord_index + 1) + ", out of range (" + std::to_string(texcoords) + ")");
        }
        const auto [it, added] = index_of.emplace(std::make_pair(idx.vertex_index, idx.texcoord_index), int(mesh.positions.size()));
        if (added) {
          const float* v = &attrib.vertices[3 * idx.vertex_index];
          mesh.positions.emplace_back(v[0], v[1], v[2]);
          if (idx.texcoord_index >= 0) {
            const float* t = &attrib.texcoords[2 * idx.texcoord_index];
            mesh.texcoords.emplace_back(t[0], 1.f - t[1]);  // OBJ's v points up
          } else {
            mesh.texcoords.emplace_back(0.f, 0.f);
          }
          if (has_colors) {
            const float* c = &attrib.colors[3 * idx.vertex_index];
            mesh.colors.emplace_back(c[0], c[1], c[2], 1.f);
          }
        }
        face[k] = it->second;
      }
      corner += 3;
      const int material = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      mesh.faces.push_back(face);
      mesh.face_material.push_back(material >= 0 && material < default_material ? material : default_material);
    }
  }
  return asset;
}

// The bytes of one accessor element i, after checking that the whole accessor lies inside its
// buffer view and buffer.
struct AccessorView {
  const unsigned char* data = nullptr;
  size_t stride = 0, count = 0;
  int components = 0, component_type = 0;
  bool normalized = false;
};

AccessorView CheckedAccessor(const tinygltf::Model& model, int index, const std::string& where, const std::string& what) {
  if (index < 0 || size_t(index) >= model.accessors.size()) throw InputError(where + ": " + what + " accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[index];
  if (a.sparse.isSparse) throw InputError(where + ": " + what + " uses a sparse accessor (not supported)");
  if (a.bufferView < 0 || size_t(a.bufferView) >= model.bufferViews.size()) throw InputError(where + ": " + what + " accessor has no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) throw InputError(where + ": " + what + " buffer view has no buffer");
  const tinygltf::Buffer& buffer = model.buffers[view.buffer];
  AccessorView out;
  out.components = tinygltf::GetNumComponentsInType(a.type);
  out.component_type = a.componentType;
  out.normalized = a.normalized;
  const int component_bytes = tinygltf::GetComponentSizeInBytes(a.componentType);
  if (out.components <= 0 || component_bytes <= 0) throw InputError(where + ": " + what + " accessor has an unknown type");
  const size_t element = size_t(out.components) * component_bytes;
  out.stride = view.byteStride ? view.byteStride : element;
  out.count = a.count;
  const size_t start = view.byteOffset + a.byteOffset;
  const size_t end = a.count ? start + out.stride * (a.count - 1) + element : start;
  if (end > view.byteOffset + view.byteLength || end > buffer.data.size()) {
    throw InputError(where + ": " + what + " accessor reads past its buffer (" + std::to_string(end) + " > " +
                     std::to_string(std::min(view.byteOffset + view.byteLength, buffer.data.size())) + " bytes)");
  }
  out.data = buffer.data.data() + start;
  return out;
}

double ReadComponent(const AccessorView& a, size_t i, int c) {
  const unsigned char* p = a.data + i * a.stride;
  switch (a.component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p + 4 * c, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: { const double v = p[c]; return a.normalized ? v / 255 : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p + 2 * c, 2); return a.normalized ? v / 65535.0 : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p + 4 * c, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p + c, 1); return a.normalized ? std::max(v / 127.0, -1.0) : v; }
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p + 2 * c, 2); return a.normalized ? std::max(v / 32767.0, -1.0) : v; }
  }
  return 0;
}

Eigen::Matrix4d NodeMatrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = node.matrix[k];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

void AddGltfMesh(const tinygltf::Model& model, int mesh_index, const Eigen::Matrix4d& transform, Asset3D& asset,
                 const std::string& where) {
  if (mesh_index < 0 || size_t(mesh_index) >= model.meshes.size()) throw InputError(where + ": node uses mesh " + std::to_string(mesh_index) + " that does not exist");
  Mesh& mesh = asset.mesh;
  const int default_material = int(asset.materials.size()) - 1;
  for (const tinygltf::Primitive& primitive : model.meshes[mesh_index].primitives) {
    if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1) continue;  // points, lines, strips
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end()) throw InputError(where + ": a primitive has no POSITION");
    const AccessorView p = CheckedAccessor(model, position->second, where, "POSITION");
    if (p.components != 3) throw InputError(where + ": POSITION is not VEC3");
    const size_t base = mesh.positions.size();
    for (size_t i = 0; i < p.count; ++i) {
      const Eigen::Vector4d v(ReadComponent(p, i, 0), ReadComponent(p, i, 1), ReadComponent(p, i, 2), 1);
      const Eigen::Vector4d w = transform * v;
      if (!w.head<3>().allFinite()) throw InputError(where + ": POSITION " + std::to_string(i) + " is not finite");
      mesh.positions.emplace_back(w.head<3>().cast<float>());
    }
    const auto texcoord = primitive.attributes.find("TEXCOORD_0");
    if (texcoord != primitive.attributes.end()) {
      const AccessorView t = CheckedAccessor(model, texcoord->second, where, "TEXCOORD_0");
      if (t.count != p.count || t.components != 2) throw InputError(where + ": TEXCOORD_0 does not match POSITION");
      for (size_t i = 0; i < t.count; ++i) mesh.texcoords.emplace_back(float(ReadComponent(t, i, 0)), float(ReadComponent(t, i, 1)));
    } else {
      mesh.texcoords.resize(mesh.positions.size(), Eigen::Vector2f::Zero());
    }
    const auto color = primitive.attributes.find("COLOR_0");
    if (color != primitive.attributes.end()) {
      const AccessorView c = CheckedAccessor(model, color->second, where, "COLOR_0");
      if (c.count != p.count || (c.components != 3 && c.components != 4)) throw InputError(where + ": COLOR_0 does not match POSITION");
      mesh.colors.resize(base, Eigen::Vector4f::Ones());
      for (size_t i = 0; i < c.count; ++i) {
        mesh.colors.emplace_back(float(ReadComponent(c, i, 0)), float(ReadComponent(c, i, 1)), float(ReadComponent(c, i, 2)),
                                 c.components == 4 ? float(ReadComponent(c, i, 3)) : 1.f);
      }
    } else if (!mesh.colors.empty()) {
      mesh.colors.resize(mesh.positions.size(), Eigen::Vector4f::Ones());
    }
    std::vector<uint32_t> indices;
    if (primitive.indices >= 0) {
      const AccessorView ix = CheckedAccessor(model, primitive.indices, where, "indices");
      if (ix.components != 1) throw InputError(where + ": indices are not SCALAR");
      for (size_t i = 0; i < ix.count; ++i) indices.push_back(uint32_t(ReadComponent(ix, i, 0)));
    } else {
      for (size_t i = 0; i < p.count; ++i) indices.push_back(uint32_t(i));
    }
    if (indices.size() % 3) throw InputError(where + ": a triangle primitive has " + std::to_string(indices.size()) + " indices");
    const int material = primitive.material >= 0 && primitive.material < default_material ? primitive.material : default_material;
    for (size_t i = 0; i < indices.size(); i += 3) {
      for (int k = 0; k < 3; ++k)
        if (indices[i + k] >= p.count) {
          throw InputError(where + ": index " + std::to_string(indices[i + k]) + " is out of range (" + std::to_string(p.count) + " vertices)");
        }
      mesh.faces.emplace_back(int(base + indices[i]), int(base + indices[i + 1]), int(base + indices[i + 2]));
      mesh.face_material.push_back(material);
    }
  }
}

Asset3D ReadGltf(const std::filesystem::path& path, bool& ours) {
  const std::string where = path.string();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  const bool binary = path.extension() == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path.string())
                         : loader.LoadASCIIFromFile(&model, &error, &warning, path.string());
  if (!ok) {
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw InputError(where + ": cannot read glTF" + (error.empty() ? "" : ": " + error));
  }
  ours = model.asset.generator == "svg360";
  Asset3D asset;
  for (const tinygltf::Material& m : model.materials) {
    MeshMaterial material;
    material.name = m.name;
    material.linear_factors = true;
    const auto& pbr = m.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() == 4) {
      material.base_color = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2]),
                             float(pbr.baseColorFactor[3])};
    }
    if (m.alphaMode != "BLEND") material.base_color[3] = 1.f;
    const int texture = pbr.baseColorTexture.index;
    if (texture >= 0) {
      if (size_t(texture) >= model.textures.size()) throw InputError(where + ": material '" + m.name + "' uses a missing texture");
      const tinygltf::Texture& t = model.textures[texture];
      if (t.source < 0 || size_t(t.source) >= model.images.size()) throw InputError(where + ": texture " + std::to_string(texture) + " has no image");
      const tinygltf::Image& image = model.images[t.source];
      if (image.bits != 8 || image.component < 3 || image.width <= 0 || image.height <= 0 ||
          image.image.size() < size_t(image.width) * image.height * image.component) {
        throw InputError(where + ": texture image '" + image.name + "' could not be decoded as 8-bit RGB(A)");
      }
      const cv::Mat raw(image.height, image.width, image.component == 4 ? CV_8UC4 : CV_8UC3, const_cast<unsigned char*>(image.image.data()));
      if (image.component == 4) material.texture = raw.clone();
      else cv::cvtColor(raw, material.texture, cv::COLOR_RGB2RGBA);
      if (t.sampler >= 0 && size_t(t.sampler) < model.samplers.size()) {
        material.nearest_filter = model.samplers[t.sampler].magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
      }
    }
    asset.materials.push_back(material);
  }
  asset.materials.push_back({"default", {1, 1, 1, 1}, {}, false, true, 0});

  // Nodes of the default scene (or the first), depth first with their transforms.
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
    for (int n : model.scenes[scene].nodes) stack.emplace_back(n, Eigen::Matrix4d::Identity());
  } else {
    for (size_t m = 0; m < model.meshes.size(); ++m) AddGltfMesh(model, int(m), Eigen::Matrix4d::Identity(), asset, where);
  }
  int visited = 0;
  while (!stack.empty()) {
    const auto [n, parent] = stack.back();
    stack.pop_back();
    if (n < 0 || size_t(n) >= model.nodes.size()) throw InputError(where + ": scene uses node " + std::to_string(n) + " that does not exist");
    if (++visited > 1000000) throw InputError(where + ": node hierarchy has a cycle");
    const tinygltf::Node& node = model.nodes[n];
    const Eigen::Matrix4d transform = parent * NodeMatrix(node);
    if (node.mesh >= 0) AddGltfMesh(model, node.mesh, transform, asset, where);
    for (int child : node.children) stack.emplace_back(child, transform);
  }
  return asset;
}

}  // namespace

Asset3D ReadMeshAsset(const std::filesystem::path& path, bool* written_by_svg360) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": no such file");
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  Asset3D asset;
  bool ours = false;
  if (ext == ".obj") asset = ReadObj(path, ours);
  else if (ext == ".gltf" || ext == ".glb") asset = ReadGltf(path, ours);
  else throw InputError(path.string() + ": mesh: expects .obj, .gltf or .glb");
  if (asset.mesh.faces.empty()) throw InputError(path.string() + ": the mesh has no triangles");
  for (const Eigen::Vector3f& p : asset.mesh.positions)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e6f) throw InputError(path.string() + ": a vertex is not finite or beyond +-1e6");
  if (written_by_svg360) *written_by_svg360 = ours;
  return asset;
}

}  // namespace svg360
