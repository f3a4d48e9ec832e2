#include "svg360/import/gaussian_ply_reader.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "svg360/util/error.h"

namespace svg360 {

namespace {

constexpr size_t kMaxGaussians = size_t{50} << 20;  // 52 M: far beyond any TRELLIS asset

constexpr double kMaxCoordinate = 1e6;

constexpr double kMinLogScale = -30, kMaxLogScale = 15;

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParseType(const std::string& name, Type& type) {
  static const std::map<std::string, Type> kTypes = {
      {"char", Type::kInt8},     {"int8", Type::kInt8},       {"uchar", Type::kUint8},   {"uint8", Type::kUint8},
      {"short", Type::kInt16},   {"int16", Type::kInt16},     {"ushort", Type::kUint16}, {"uint16", Type::kUint16},
      {"int", Type::kInt32},     {"int32", Type::kInt32},     {"uint", Type::kUint32},   {"uint32", Type::kUint32},
      {"float", Type::kFloat32}, {"float32", Type::kFloat32}, {"double", Type::kFloat64}, {"float64", Type::kFloat64}};
  const auto it = kTypes.find(name);
  if (it == kTypes.end()) return false;
  type = it->second;
  return true;
}

int TypeBytes(Type t) {
  switch (t) {
    case Type::kInt8: case Type::kUint8: return 1;
    case Type::kInt16: case Type::kUint16: return 2;
    case Type::kInt32: case Type::kUint32: case Type::kFloat32: return 4;
    case Type::kFloat64: return 8;
  }
  return 0;
}

bool IsInteger(Type t) { return t != Type::kFloat32 && t != Type::kFloat64; }

struct Property {
  std::string name;
  Type type = Type::kFloat32;
  bool is_list = false;
  Type count_type = Type::kUint8;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
  bool HasLists() const {
    for (const Property& p : properties)
      if (p.is_list) return true;
    return false;
  }
  size_t Stride() const {
    size_t s = 0;
    for (const Property& p : properties) s += TypeBytes(p.type);
    return s;
  }
};

struct Header {
  std::string format;
  std::vector<Element> elements;
  bool ours = false;
  size_t data_offset = 0;
};

Header ParseHeader(std::istream& in, const std::string& where) {
  Header h;
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r")) throw InputError(where + ": not a PLY file (no 'ply' magic)");
  bool ended = false;
  int lines = 0;
  while (std::getline(in, line)) {
    if (++lines > 100000) throw InputError(where + ": PLY header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    if (keyword == "format") {
      std::string version;
      words >> h.format >> version;
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian") {
        throw InputError(where + ": unknown PLY format '" + h.format + "'");
      }
    } else if (keyword == "comment") {
      std::string word;
      words >> word;
      if (word == "svg360") h.ours = true;
    } else if (keyword == "obj_info" || keyword.empty()) {
    } else if (keyword == "element") {
      Element e;
      std::string count;
      words >> e.name >> count;
      char* end = nullptr;
      const unsigned long long n = std::strtoull(count.c_str(), &end, 10);
      if (count.empty() || *end != '\0' || count[0] == '-') throw InputError(where + ": bad element count '" + count + "' for '" + e.name + "'");
      e.count = size_t(n);
      h.elements.push_back(e);
    } else if (keyword == "property") {
      if (h.elements.empty()) throw InputError(where + ": PLY property before any element");
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        p.is_list = true;
        if (!ParseType(count_type, p.count_type) || !ParseType(item_type, p.type) || !IsInteger(p.count_type)) {
          throw InputError(where + ": bad list property types '" + count_type + " " + item_type + "'");
        }
      } else {
        words >> p.name;
        if (!ParseType(type, p.type)) throw InputError(where + ": unknown PLY property type '" + type + "' for '" + p.name + "'");
      }
      h.elements.back().properties.push_back(p);
    } else {
      throw InputError(where + ": unknown PLY header line '" + line + "'");
    }
  }
  if (!ended) throw InputError(where + ": PLY header has no end_header");
  if (h.format.empty()) throw InputError(where + ": PLY header has no format line");
  h.data_offset = size_t(in.tellg());
  return h;
}

double ReadBinary(const char* p, Type t, bool big_endian) {
  char b[8];
  const int n = TypeBytes(t);
  std::memcpy(b, p, n);
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
  switch (t) {
    case Type::kInt8: { int8_t v; std::memcpy(&v, b, 1); return v; }
    case Type::kUint8: { uint8_t v; std::memcpy(&v, b, 1); return v; }
    case Type::kInt16: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case Type::kUint16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case Type::kInt32: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case Type::kUint32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case Type::kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
    case Type::kFloat64: { double v; std::memcpy(&v, b, 8); return v; }
  }
  return 0;
}

// Column index of every property the Gaussian layout uses (-1 = absent).
struct Columns {
  int x = -1, y = -1, z = -1, opacity = -1, part = -1;
  int dc[3] = {-1, -1, -1}, scale[3] = {-1, -1, -1}, rot[4] = {-1, -1, -1, -1};
  std::vector<int> rest;
};

Columns FindColumns(const Element& vertex, const std::string& where, int& sh_degree) {
  Columns c;
  std::map<std::string, int> index;
  for (size_t i = 0; i < vertex.properties.size(); ++i) index[vertex.properties[i].name] = int(i);
  auto need = [&](const std::string& name) {
    const auto it = index.find(name);
    if (it == index.end()) {
      throw InputError(where + ": vertex property '" + name +
                       "' is missing: not a 3D Gaussian PLY (expected x y z f_dc_0..2 opacity scale_0..2 rot_0..3)");
    }
    if (!vertex.properties[it->second].is_list && IsInteger(vertex.properties[it->second].type)) {
      throw InputError(where + ": vertex property '" + name + "' has an integer type; 3D Gaussian parameters are float");
    }
    return it->second;
  };
  c.x = need("x"), c.y = need("y"), c.z = need("z"), c.opacity = need("opacity");
  for (int k = 0; k < 3; ++k) c.dc[k] = need("f_dc_" + std::to_string(k)), c.scale[k] = need("scale_" + std::to_string(k));
  for (int k = 0; k < 4; ++k) c.rot[k] = need("rot_" + std::to_string(k));
  for (int k = 0;; ++k) {
    const auto it = index.find("f_rest_" + std::to_string(k));
    if (it == index.end()) break;
    c.rest.push_back(need(it->first));
  }
  const int rest = int(c.rest.size());
  sh_degree = -1;
  for (int d = 0; d <= 3; ++d)
    if (rest == 3 * ((d + 1) * (d + 1) - 1)) sh_degree = d;
  if (sh_degree < 0) {
    throw InputError(where + ": " + std::to_string(rest) + " f_rest_* properties match no SH degree 0-3 (0, 9, 24 or 45)");
  }
  if (const auto it = index.find("part"); it != index.end()) {
    if (!IsInteger(vertex.properties[it->second].type)) throw InputError(where + ": vertex property 'part' must be an integer type");
    c.part = it->second;
  }
  for (const Property& p : vertex.properties)
    if (p.is_list) throw InputError(where + ": vertex property '" + p.name + "' is a list; Gaussian PLYs have none");
  return c;
}

float Sigmoid(double x) { return float(1.0 / (1.0 + std::exp(-x))); }

// The vertex element's index and the bytes of the (binary) elements before it, which are skipped.
struct VertexRows {
  size_t index = 0;
  size_t skip_bytes = 0;
};

VertexRows LocateVertexRows(const Header& h, const std::string& where) {
  VertexRows rows;
  rows.index = h.elements.size();
  for (size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].name == "vertex") {
      rows.index = i;
      break;
    }
  if (rows.index == h.elements.size()) throw InputError(where + ": PLY has no 'vertex' element");
  const Element& vertex = h.elements[rows.index];
  if (vertex.count == 0) throw InputError(where + ": PLY has 0 vertices (no Gaussians)");
  if (vertex.count > kMaxGaussians) {
    throw InputError(where + ": PLY claims " + std::to_string(vertex.count) + " Gaussians, more than the limit " + std::to_string(kMaxGaussians));
  }
  for (size_t i = 0; i < rows.index; ++i) {
    if (h.elements[i].HasLists()) throw InputError(where + ": element '" + h.elements[i].name + "' before the vertices has list properties");
    rows.skip_bytes += h.elements[i].count * h.elements[i].Stride();
  }
  return rows;
}

// The header's claim checked against the file's size, before anything is allocated.
void CheckVertexDataFits(const Header& h, const VertexRows& rows, size_t file_size, const std::string& where) {
  const Element& vertex = h.elements[rows.index];
  const bool binary = h.format != "ascii";
  const size_t n = vertex.count;
  const size_t available = file_size - h.data_offset;
  // Binary rows have a fixed size, ASCII values take at least two bytes ("0 ").
  const size_t least = binary ? n * vertex.Stride() : n * vertex.properties.size() * 2;
  const size_t before = binary ? rows.skip_bytes : 0;  // ASCII rows before the vertices: size unknown
  if (before + least > available) {
    throw InputError(where + ": PLY header claims " + std::to_string(n) + " vertices (at least " + std::to_string(least) +
                     " bytes) but the file holds only " + std::to_string(available > before ? available - before : 0) +
                     " bytes after the header (truncated?)");
  }
}

// Appends vertices to a cloud, each checked: finite values, positions within +-1e6, log scales
// in [-30, 15], a non-zero rotation, part ids in 0..65535.
class GaussianAppender {
 public:
  GaussianAppender(const Element& vertex, const Columns& columns, int sh_degree, const std::string& where,
                   GaussianCloud& cloud)
      : vertex_(vertex), c_(columns), where_(where), g_(cloud) {
    g_.sh_degree = sh_degree;
    const size_t n = vertex.count;
    g_.positions.reserve(n);
    g_.scales.reserve(n);
    g_.rotations.reserve(n);
    g_.opacities.reserve(n);
    g_.sh.reserve(n * g_.ShCount());
    if (c_.part >= 0) g_.labels.reserve(n);
  }

  // Vertex i's values (v[k] = property k).
  void Append(const double* v, size_t i) {
    for (size_t k = 0; k < vertex_.properties.size(); ++k) {
      if (!std::isfinite(v[k])) {
        throw InputError(where_ + ": vertex " + std::to_string(i) + " property '" + vertex_.properties[k].name + "' is not finite");
      }
    }
    const std::string at = where_ + ": vertex " + std::to_string(i) + ": ";
    const Eigen::Vector3d p(v[c_.x], v[c_.y], v[c_.z]);
    if (p.cwiseAbs().maxCoeff() > kMaxCoordinate) throw InputError(at + "position beyond +-1e6");
    g_.positions.push_back(p.cast<float>());
    Eigen::Vector3f scale;
    for (int k = 0; k < 3; ++k) {
      const double log_scale = v[c_.scale[k]];
      if (log_scale < kMinLogScale || log_scale > kMaxLogScale) {
        throw InputError(at + "log scale " + std::to_string(log_scale) + " outside [-30, 15]");
      }
      scale[k] = float(std::exp(log_scale));
    }
    g_.scales.push_back(scale);
    // Normalised in double: float components of 1e-20 would square to zero.
    const Eigen::Quaterniond q(v[c_.rot[0]], v[c_.rot[1]], v[c_.rot[2]], v[c_.rot[3]]);
    if (!(q.norm() > 1e-30)) throw InputError(at + "rotation quaternion is zero");
    g_.rotations.push_back(q.normalized().cast<float>());
    g_.opacities.push_back(Sigmoid(v[c_.opacity]));
    const int sh_count = g_.ShCount(), rest_per_channel = sh_count - 1;
    const size_t first = g_.sh.size();
    g_.sh.resize(first + sh_count);
    for (int ch = 0; ch < 3; ++ch) {
      g_.sh[first][ch] = float(v[c_.dc[ch]]);
      // f_rest is channel-major: all of R's coefficients, then G's, then B's.
      for (int k = 0; k < rest_per_channel; ++k) g_.sh[first + 1 + k][ch] = float(v[c_.rest[ch * rest_per_channel + k]]);
    }
    if (c_.part >= 0) {
      const double label = v[c_.part];
      if (label < 0 || label > 65535) throw InputError(at + "part " + std::to_string(label) + " outside 0..65535");
      g_.labels.push_back(uint16_t(label));
    }
  }

 private:
  const Element& vertex_;
  const Columns& c_;
  const std::string& where_;
  GaussianCloud& g_;
};

// The vertex rows of a binary file (either endianness).
void ReadBinaryVertices(std::ifstream& in, const Header& h, const VertexRows& rows, const std::string& where,
                        GaussianAppender& append) {
  const Element& vertex = h.elements[rows.index];
  const bool big_endian = h.format == "binary_big_endian";
  in.seekg(std::streamoff(h.data_offset + rows.skip_bytes));
  std::vector<char> row(vertex.Stride());
  std::vector<double> values(vertex.properties.size());
  for (size_t i = 0; i < vertex.count; ++i) {
    if (!in.read(row.data(), std::streamsize(row.size()))) throw InputError(where + ": PLY data ends at vertex " + std::to_string(i));
    size_t offset = 0;
    for (size_t k = 0; k < values.size(); ++k) {
      const Type t = vertex.properties[k].type;
      values[k] = ReadBinary(row.data() + offset, t, big_endian);
      offset += TypeBytes(t);
    }
    append.Append(values.data(), i);
  }
}

// The vertex rows of an ASCII file, after the lines of the elements before them.
void ReadAsciiVertices(std::ifstream& in, const Header& h, const VertexRows& rows, const std::string& where,
                       GaussianAppender& append) {
  const Element& vertex = h.elements[rows.index];
  for (size_t i = 0; i < rows.index; ++i) {
    for (size_t r = 0; r < h.elements[i].count; ++r) {
      std::string line;
      if (!std::getline(in, line)) throw InputError(where + ": PLY data ends inside element '" + h.elements[i].name + "'");
    }
  }
  std::string token;
  std::vector<double> values(vertex.properties.size());
  for (size_t i = 0; i < vertex.count; ++i) {
    for (size_t k = 0; k < values.size(); ++k) {
      if (!(in >> token)) {
        throw InputError(where + ": PLY header claims " + std::to_string(vertex.count) + " vertices but the data ends at vertex " +
                         std::to_string(i));
      }
      char* end = nullptr;
      values[k] = std::strtod(token.c_str(), &end);
      if (*end != '\0') throw InputError(where + ": vertex " + std::to_string(i) + ": '" + token + "' is not a number");
    }
    append.Append(values.data(), i);
  }
}

// What the reader found, with the axes resolved (detect: ours when the header says so).
PlyReport ReportOf(const Header& h, size_t gaussians, int sh_degree, bool has_labels, PlyAxes axes) {
  PlyReport r;
  r.format = h.format;
  r.gaussians = gaussians;
  r.sh_degree = sh_degree;
  r.has_labels = has_labels;
  r.written_by_svg360 = h.ours;
  r.axes = axes;
  r.axes_reason = "--axes " + ToString(axes);
  if (axes == PlyAxes::kDetect) {
    r.axes = h.ours ? PlyAxes::kInria : PlyAxes::kTrellis;
    r.axes_reason = h.ours ? "the header says svg360 wrote it (our object axes)" : "no svg360 comment: TRELLIS's save_ply convention";
  }
  return r;
}

}  // namespace

Eigen::Matrix3f PlyAxesToObject(PlyAxes axes) {
  if (axes == PlyAxes::kTrellis) return Eigen::Vector3f(-1, -1, 1).asDiagonal();
  return Eigen::Matrix3f::Identity();
}

GaussianCloud ReadGaussianPly(const std::filesystem::path& path, PlyAxes axes, PlyReport* report) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where + ": cannot open");
  const Header h = ParseHeader(in, where);
  in.seekg(0, std::ios::end);
  const size_t file_size = size_t(in.tellg());
  in.seekg(std::streamoff(h.data_offset));
  const VertexRows rows = LocateVertexRows(h, where);
  const Element& vertex = h.elements[rows.index];
  int sh_degree = 0;
  const Columns c = FindColumns(vertex, where, sh_degree);
  CheckVertexDataFits(h, rows, file_size, where);
  GaussianCloud g;
  GaussianAppender append(vertex, c, sh_degree, where, g);
  if (h.format != "ascii") ReadBinaryVertices(in, h, rows, where, append);
  else ReadAsciiVertices(in, h, rows, where, append);
  const PlyReport r = ReportOf(h, vertex.count, sh_degree, c.part >= 0, axes);
  const Eigen::Matrix3f to_object = PlyAxesToObject(r.axes);
  if (!to_object.isIdentity()) g.Transform(to_object, 1.f, Eigen::Vector3f::Zero());
  if (report) *report = r;
  return g;
}

}  // namespace svg360
