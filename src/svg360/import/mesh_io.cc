// Mesh readers for `--lifter mesh:FILE`: OBJ through tinyobjloader, glTF 2.0 / GLB through
// tinygltf. Both produce an Asset3D with an imported material per face (no bodies).
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>

#include "svg360/import/import.h"
#include "svg360/util/error.h"
#include "svg360/util/opencv_extra.h"

namespace svg360 {

namespace {

constexpr uintmax_t kMaxReferencedFileBytes = uintmax_t(1) << 30;  // import.h documents 1 GiB

cv::Mat ToRgba(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 4) cv::cvtColor(image, out, cv::COLOR_BGRA2RGBA);
  else if (image.channels() == 3) cv::cvtColor(image, out, cv::COLOR_BGR2RGBA);
  else cv::cvtColor(image, out, cv::COLOR_GRAY2RGBA);
  if (out.depth() == CV_16U) out.convertTo(out, CV_8U, 1.0 / 257);
  return out;
}



// tinyobjloader's material reader, limited to regular files beside the OBJ.
class MaterialFileBesideObj : public tinyobj::MaterialReader {
 public:
  explicit MaterialFileBesideObj(std::filesystem::path dir) : dir_(std::move(dir)) {}
  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials, std::map<std::string, int>* index,
                  std::string* warning, std::string* error) override {
    const std::string path = (dir_ / name).string();
    std::string why;
    if (!IsReadableReferencedFile(path, &why)) {
      if (warning) *warning += "material library " + why + "\n";
      return false;
    }
    std::ifstream in(path);
    tinyobj::LoadMtl(index, materials, &in, warning, error);
    return true;
  }

 private:
  std::filesystem::path dir_;
};

// Parses an OBJ (triangulated; its material libraries only from regular files beside it).
void LoadObjFile(const std::filesystem::path& path, tinyobj::attrib_t& attrib, std::vector<tinyobj::shape_t>& shapes,
                 std::vector<tinyobj::material_t>& materials) {
  std::ifstream in(path);
  MaterialFileBesideObj material_reader(path.parent_path());
  std::string warning, error;
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, &in, &material_reader, /*triangulate=*/true,
                        /*default_vcols_fallback=*/true)) {
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw InputError(path.string() + ": cannot read OBJ" + (error.empty() ? "" : ": " + error));
  }
}

// An OBJ material as ours: Kd and d, map_Kd read beside the OBJ.
MeshMaterial ObjMaterial(const tinyobj::material_t& m, const std::filesystem::path& path) {
  MeshMaterial material;
  material.name = m.name;
  material.base_color = {m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve};
  if (!m.diffuse_texname.empty()) {
    const std::filesystem::path texture = path.parent_path() / m.diffuse_texname;
    std::string why;
    if (!IsReadableReferencedFile(texture.string(), &why)) throw InputError(path.string() + ": material '" + m.name + "': texture " + why);
    const cv::Mat image = ReadImageFile(texture.string(), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw InputError(path.string() + ": material '" + m.name + "': cannot read texture " + texture.string());
    material.texture = ToRgba(image);
  }
  return material;
}

Asset3D ReadObj(const std::filesystem::path& path, bool& ours) {
  const std::string where = path.string();
  {
    std::ifstream head(path);
    std::string first;
    std::getline(head, first);
    ours = first.rfind("# svg360", 0) == 0;
  }
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  LoadObjFile(path, attrib, shapes, materials);
  const size_t vertices = attrib.vertices.size() / 3, texcoords = attrib.texcoords.size() / 2;
  Asset3D asset;
  Mesh& mesh = asset.mesh;
  for (const tinyobj::material_t& m : materials) asset.materials.push_back(ObjMaterial(m, path));
  const int default_material = int(asset.materials.size());
  asset.materials.push_back({"default", {0.8f, 0.8f, 0.8f, 1.f}, {}, false, false, 0});
  const bool has_colors = attrib.colors.size() == attrib.vertices.size() &&
                          std::any_of(attrib.colors.begin(), attrib.colors.end(), [](float c) { return c != 1.f; });

  // One mesh vertex per distinct (position, texcoord) pair.
  std::map<std::pair<int, int>, int> index_of;
  for (const tinyobj::shape_t& shape : shapes) {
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

// Where a mesh node's vertices go: the node's world matrix, or, for a skinned node, one matrix
// per joint of its skin (glTF 2.0 §3.7.3: then the node's own transform is ignored).
struct MeshPlacement {
  Eigen::Matrix4d node = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Matrix4d> joints;  // empty: not skinned
};

// Per-vertex skinning matrices of one primitive: sum over its JOINTS_n/WEIGHTS_n sets of
// weight x joint matrix, weights normalised to sum 1 (the spec asks writers for that; a vertex
// with no weight keeps the node's matrix). Empty when the primitive has no JOINTS_0/WEIGHTS_0.
std::vector<Eigen::Matrix4d> SkinnedVertexMatrices(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                                                   const MeshPlacement& placement, size_t vertices, const std::string& where) {
  std::vector<Eigen::Matrix4d> out;
  if (placement.joints.empty()) return out;
  std::vector<double> total(vertices, 0.0);
  for (int set = 0;; ++set) {
    const auto joints = primitive.attributes.find("JOINTS_" + std::to_string(set));
    const auto weights = primitive.attributes.find("WEIGHTS_" + std::to_string(set));
    if (joints == primitive.attributes.end() || weights == primitive.attributes.end()) break;
    const AccessorView j = CheckedAccessor(model, joints->second, where, joints->first);
    const AccessorView w = CheckedAccessor(model, weights->second, where, weights->first);
    if (j.count != vertices || w.count != vertices || j.components != 4 || w.components != 4)
      throw InputError(where + ": " + joints->first + "/" + weights->first + " do not match POSITION");
    if (out.empty()) out.assign(vertices, Eigen::Matrix4d::Zero());
    for (size_t i = 0; i < vertices; ++i)
      for (int k = 0; k < 4; ++k) {
        const double weight = ReadComponent(w, i, k);
        if (!std::isfinite(weight) || weight < 0) throw InputError(where + ": " + weights->first + " " + std::to_string(i) + " is negative or not finite");
        if (weight == 0) continue;
        const double joint = ReadComponent(j, i, k);
        if (!(joint >= 0 && joint < double(placement.joints.size())))
          throw InputError(where + ": " + joints->first + " " + std::to_string(i) + " names joint " + std::to_string(int64_t(joint)) +
                           ", out of range (" + std::to_string(placement.joints.size()) + " joints)");
        out[i] += weight * placement.joints[size_t(joint)];
        total[i] += weight;
      }
  }
  for (size_t i = 0; i < out.size(); ++i) out[i] = total[i] > 0 ? Eigen::Matrix4d(out[i] / total[i]) : placement.node;
  return out;
}

void AddGltfMesh(const tinygltf::Model& model, int mesh_index, const MeshPlacement& placement, Asset3D& asset,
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
    const std::vector<Eigen::Matrix4d> skinned = SkinnedVertexMatrices(model, primitive, placement, p.count, where);
    const size_t base = mesh.positions.size();
    for (size_t i = 0; i < p.count; ++i) {
      const Eigen::Vector4d v(ReadComponent(p, i, 0), ReadComponent(p, i, 1), ReadComponent(p, i, 2), 1);
      const Eigen::Vector4d w = (skinned.empty() ? placement.node : skinned[i]) * v;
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
      if (ix.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ix.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ix.component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        throw InputError(where + ": indices are not unsigned integers");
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

// Every node's world matrix (its ancestors' transforms times its own). glTF's node graph is a
// forest: a node with two parents, a cycle or a child that does not exist is refused.
std::vector<Eigen::Matrix4d> WorldMatrices(const tinygltf::Model& model, const std::string& where) {
  const size_t count = model.nodes.size();
  std::vector<int> parent(count, -1);
  for (size_t n = 0; n < count; ++n)
    for (int child : model.nodes[n].children) {
      if (child < 0 || size_t(child) >= count) throw InputError(where + ": node " + std::to_string(n) + " has child " + std::to_string(child) + " that does not exist");
      if (parent[child] >= 0 || size_t(child) == n) throw InputError(where + ": node " + std::to_string(child) + " has more than one parent, or is its own");
      parent[child] = int(n);
    }
  std::vector<Eigen::Matrix4d> world(count);
  std::vector<int> state(count, 0);  // 0 to do, 1 on the current chain, 2 done
  for (size_t start = 0; start < count; ++start) {
    std::vector<int> chain;  // start and its ancestors not yet done, child first
    for (int n = int(start); n >= 0 && state[n] != 2; n = parent[n]) {
      if (state[n] == 1) throw InputError(where + ": node hierarchy has a cycle through node " + std::to_string(n));
      state[n] = 1;
      chain.push_back(n);
    }
    for (auto n = chain.rbegin(); n != chain.rend(); ++n) {
      const Eigen::Matrix4d local = NodeMatrix(model.nodes[*n]);
      world[*n] = parent[*n] >= 0 ? Eigen::Matrix4d(world[parent[*n]] * local) : local;
      state[*n] = 2;
    }
  }
  return world;
}

// One matrix per joint of `skin`: the joint's world matrix times its inverse bind matrix
// (identity when the skin has none), which takes a bind-pose vertex to where the joints' pose
// puts it: the default pose every glTF viewer shows.
std::vector<Eigen::Matrix4d> JointMatrices(const tinygltf::Model& model, int skin_index, const std::vector<Eigen::Matrix4d>& world,
                                           const std::string& where) {
  if (size_t(skin_index) >= model.skins.size()) throw InputError(where + ": node uses skin " + std::to_string(skin_index) + " that does not exist");
  const tinygltf::Skin& skin = model.skins[skin_index];
  if (skin.joints.empty()) throw InputError(where + ": skin " + std::to_string(skin_index) + " has no joints");
  AccessorView inverse_bind;
  if (skin.inverseBindMatrices >= 0) {
    inverse_bind = CheckedAccessor(model, skin.inverseBindMatrices, where, "inverseBindMatrices");
    if (inverse_bind.components != 16 || inverse_bind.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT ||
        inverse_bind.count < skin.joints.size())
      throw InputError(where + ": skin " + std::to_string(skin_index) + ": inverseBindMatrices are not one float MAT4 per joint");
  }
  std::vector<Eigen::Matrix4d> joints;
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const int node = skin.joints[j];
    if (node < 0 || size_t(node) >= world.size()) throw InputError(where + ": skin " + std::to_string(skin_index) + " uses joint node " + std::to_string(node) + " that does not exist");
    Eigen::Matrix4d bind = Eigen::Matrix4d::Identity();
    if (inverse_bind.data)
      for (int k = 0; k < 16; ++k) bind(k % 4, k / 4) = ReadComponent(inverse_bind, j, k);  // column-major
    joints.push_back(world[node] * bind);
  }
  return joints;
}

// tinygltf reading files only through IsReadableReferencedFile, and never writing.
tinygltf::FsCallbacks ConfinedFiles() {
  tinygltf::FsCallbacks files;
  files.FileExists = [](const std::string& p, void*) { return IsReadableReferencedFile(p, nullptr); };
  files.ExpandFilePath = [](const std::string& p, void*) { return p; };
  files.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* error, const std::string& p, void*) {
    std::string why;
    if (!IsReadableReferencedFile(p, &why)) {
      if (error) *error += why + "\n";
      return false;
    }
    return tinygltf::ReadWholeFile(out, error, p, nullptr);
  };
  files.WriteWholeFile = [](std::string* error, const std::string&, const std::vector<unsigned char>&, void*) {
    if (error) *error += "svg360 never writes while reading a glTF\n";
    return false;
  };
  files.user_data = nullptr;
  return files;
}

// A glTF material as ours: base colour factor (linear), alpha only when BLEND, the base colour
// texture decoded to RGBA.
MeshMaterial GltfMaterial(const tinygltf::Model& model, const tinygltf::Material& m, const std::string& where) {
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
  return material;
}

// The meshes of the default scene (or the first), depth first, each placed by its node (or its
// skin); without scenes, every mesh node, and the meshes no node uses at the origin.
void AddSceneMeshes(const tinygltf::Model& model, Asset3D& asset, const std::string& where) {
  const std::vector<Eigen::Matrix4d> world = WorldMatrices(model, where);
  const auto place = [&](const tinygltf::Node& node, int n) {
    MeshPlacement placement;
    placement.node = world[n];
    if (node.skin >= 0) placement.joints = JointMatrices(model, node.skin, world, where);
    return placement;
  };
  if (model.scenes.empty()) {
    // No scene: every mesh node is shown (and meshes no node uses, at the origin).
    std::vector<bool> used(model.meshes.size(), false);
    for (size_t n = 0; n < model.nodes.size(); ++n)
      if (model.nodes[n].mesh >= 0) {
        AddGltfMesh(model, model.nodes[n].mesh, place(model.nodes[n], int(n)), asset, where);
        if (size_t(model.nodes[n].mesh) < used.size()) used[model.nodes[n].mesh] = true;
      }
    for (size_t m = 0; m < model.meshes.size(); ++m)
      if (!used[m]) AddGltfMesh(model, int(m), MeshPlacement{}, asset, where);
    return;
  }
  // Nodes of the default scene (or the first), depth first.
  const int scene = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
  std::vector<int> stack(model.scenes[scene].nodes.rbegin(), model.scenes[scene].nodes.rend());
  std::vector<bool> seen(model.nodes.size(), false);
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (n < 0 || size_t(n) >= model.nodes.size()) throw InputError(where + ": scene uses node " + std::to_string(n) + " that does not exist");
    if (seen[n]) continue;  // a node listed twice (WorldMatrices already refused cycles)
    seen[n] = true;
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh >= 0) AddGltfMesh(model, node.mesh, place(node, n), asset, where);
    for (auto child = node.children.rbegin(); child != node.children.rend(); ++child) stack.push_back(*child);
  }
}

Asset3D ReadGltf(const std::filesystem::path& path, bool& ours) {
  const std::string where = path.string();
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(ConfinedFiles());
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
  for (const tinygltf::Material& m : model.materials) asset.materials.push_back(GltfMaterial(model, m, where));
  asset.materials.push_back({"default", {1, 1, 1, 1}, {}, false, true, 0});
  AddSceneMeshes(model, asset, where);
  return asset;
}

}  // namespace

bool IsReadableReferencedFile(const std::filesystem::path& path, std::string* why) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    if (why) *why = path.string() + " is not a regular file";
    return false;
  }
  if (std::filesystem::file_size(path, error) > kMaxReferencedFileBytes) {
    if (why) *why = path.string() + " is larger than 1 GiB";
    return false;
  }
  return true;
}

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
