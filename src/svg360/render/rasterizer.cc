#include "svg360/render/rasterizer.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

#include "svg360/render/splat.h"
#include "svg360/util/error.h"
#include "svg360/util/progress.h"

namespace svg360 {

namespace {

constexpr int kSubBits = 8;  // fixed-point sub-sample precision for the edge functions
constexpr int64_t kOne = int64_t{1} << kSubBits;

struct ScreenVertex {
  int64_t x, y;  // fixed point, sample space
  double fx, fy; // float, sample space
  float z;
};

struct SampleBuffer {
  int n;
  std::vector<float> depth;
  std::vector<int> face;
  explicit SampleBuffer(int n_) : n(n_), depth(size_t(n_) * n_, std::numeric_limits<float>::infinity()), face(size_t(n_) * n_, -1) {}
};

int64_t Edge(const ScreenVertex& a, const ScreenVertex& b, int64_t px, int64_t py) {
  return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
}

// Top-left style ownership: of the two triangles sharing an edge (traversed in opposite
// directions), exactly one owns samples lying exactly on it.
bool OwnsEdge(const ScreenVertex& a, const ScreenVertex& b) {
  const int64_t dy = b.y - a.y, dx = b.x - a.x;
  return dy > 0 || (dy == 0 && dx < 0);
}

// Rasterizes one triangle into `buffer`. `test_depth_limit` (if non-null) additionally requires
// the sample to be closer than that buffer's depth (transparent pass). Returns nothing; writes
// depth and face index where the triangle is the closest so far.
void RasterizeTriangle(ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, int face, SampleBuffer& buffer,
                       const SampleBuffer* closer_than) {
  int64_t area = Edge(v0, v1, v2.x, v2.y);
  if (area == 0) return;
  if (area < 0) {
    std::swap(v1, v2);
    area = -area;
  }
  const int n = buffer.n;
  const auto to_sample = [](int64_t v) { return int(v >> kSubBits); };
  int x0 = std::max(0, to_sample(std::min({v0.x, v1.x, v2.x})));
  int x1 = std::min(n - 1, to_sample(std::max({v0.x, v1.x, v2.x})));
  int y0 = std::max(0, to_sample(std::min({v0.y, v1.y, v2.y})));
  int y1 = std::min(n - 1, to_sample(std::max({v0.y, v1.y, v2.y})));
  if (x0 > x1 || y0 > y1) return;
  const int64_t bias0 = OwnsEdge(v1, v2) ? 0 : -1, bias1 = OwnsEdge(v2, v0) ? 0 : -1, bias2 = OwnsEdge(v0, v1) ? 0 : -1;
  const double inv_area = 1.0 / double(area);
  const int64_t half = kOne / 2;
  // Edge function steps per sample in x and y.
  const int64_t a12 = -(v2.y - v1.y) * kOne, b12 = (v2.x - v1.x) * kOne;
  const int64_t a20 = -(v0.y - v2.y) * kOne, b20 = (v0.x - v2.x) * kOne;
  const int64_t a01 = -(v1.y - v0.y) * kOne, b01 = (v1.x - v0.x) * kOne;
  const int64_t px0 = x0 * kOne + half, py0 = y0 * kOne + half;
  int64_t row0 = Edge(v1, v2, px0, py0), row1 = Edge(v2, v0, px0, py0), row2 = Edge(v0, v1, px0, py0);
  for (int y = y0; y <= y1; ++y) {
    int64_t e0 = row0, e1 = row1, e2 = row2;
    float* depth = buffer.depth.data() + size_t(y) * n;
    int* faces = buffer.face.data() + size_t(y) * n;
    const float* limit = closer_than ? closer_than->depth.data() + size_t(y) * n : nullptr;
    for (int x = x0; x <= x1; ++x) {
      if ((e0 + bias0) >= 0 && (e1 + bias1) >= 0 && (e2 + bias2) >= 0) {
        const float z = float((e0 * double(v0.z) + e1 * double(v1.z) + e2 * double(v2.z)) * inv_area);
        if (z < depth[x] && (!limit || z < limit[x])) {
          depth[x] = z;
          faces[x] = face;
        }
      }
      e0 += a12;
      e1 += a20;
      e2 += a01;
    }
    row0 += b12;
    row1 += b20;
    row2 += b01;
  }
}

struct TexelRead {
  cv::Vec3f color;
  int label;
};

// Texture lookup at (u, v) in 0..1 (v down), wrapping as glTF's default sampler does.
cv::Vec4f SampleMaterialTexture(const MeshMaterial& m, float u, float v) {
  const cv::Mat& t = m.texture;
  const auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const float fx = u * t.cols - 0.5f, fy = v * t.rows - 0.5f;
  if (m.nearest_filter) {
    const cv::Vec4b c = t.at<cv::Vec4b>(wrap(int(std::floor(fy + 0.5f)), t.rows), wrap(int(std::floor(fx + 0.5f)), t.cols));
    return cv::Vec4f(c[0], c[1], c[2], c[3]) / 255.f;
  }
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float ax = fx - x0, ay = fy - y0;
  cv::Vec4f sum(0, 0, 0, 0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const cv::Vec4b c = t.at<cv::Vec4b>(wrap(y0 + dy, t.rows), wrap(x0 + dx, t.cols));
      const float w = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
      sum += cv::Vec4f(c[0], c[1], c[2], c[3]) * w;
    }
  return sum / 255.f;
}

}  // namespace

Shading ParseShading(const std::string& text) {
  if (text == "flat") return Shading::kFlat;
  if (text == "toon") return Shading::kToon;
  throw InputError("--shading: expected 'flat' or 'toon', got '" + text + "'");
}
std::string ToString(Shading shading) { return shading == Shading::kFlat ? "flat" : "toon"; }

void RenderOptions::Check() const {
  CheckOption(supersample >= 1 && supersample <= 8, "--supersample", "must be 1 to 8");
  CheckOption(toon_threshold >= 0 && toon_threshold < 1, "toon threshold", "must be in [0, 1)");
  CheckOption(toon_darken > 0 && toon_darken <= 1, "toon darken", "must be in (0, 1]");
}

SplatFilter ParseSplatFilter(const std::string& text) {
  if (text == "auto") return SplatFilter::kAuto;
  if (text == "reference") return SplatFilter::kReference;
  if (text == "antialiased") return SplatFilter::kAntialiased;
  throw InputError("--splat-filter: expected 'auto', 'reference' or 'antialiased', got '" + text + "'");
}
std::string ToString(SplatFilter filter) {
  return filter == SplatFilter::kAuto ? "auto" : filter == SplatFilter::kReference ? "reference" : "antialiased";
}

Camera CameraFor(const Asset3D& asset, const ViewAngle& view) {
  return Camera(view, asset.view_size, asset.scale, asset.center.x(), asset.center.y());
}

namespace {

// Every vertex in sample space: fixed point for the edge functions, float for interpolation.
std::vector<ScreenVertex> ProjectVertices(const Mesh& mesh, const Camera& camera, int ss) {
  std::vector<ScreenVertex> screen(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d p = camera.Project(mesh.positions[i].cast<double>());
    ScreenVertex& s = screen[i];
    s.fx = p.x() * ss;
    s.fy = p.y() * ss;
    s.x = std::llround(s.fx * kOne);
    s.y = std::llround(s.fy * kOne);
    s.z = float(p.z());
  }
  return screen;
}

// The surface seen at each sample: the nearest opaque face, and the nearest see-through face in
// front of it (one layer of blending). The see-through buffer (n x n depths and faces, 32 MiB at
// 670 px x 3) is only allocated when the mesh has see-through faces: most drawings have none.
struct SampleLayers {
  SampleBuffer opaque{0}, clear{0};
  bool any_clear = false;
};

// What the renderer reads of a surface: per face, everything a sample needs (barycentric set-up,
// texture coordinates, texture, opacity) gathered once per view, so the per-sample read touches
// one record instead of the face, three vertices, three uvs and the body.
class SurfaceReader {
 public:
  SurfaceReader(const Asset3D& asset, const std::vector<ScreenVertex>& screen, const Camera& camera,
                const RenderOptions& options)
      : asset_(asset), mesh_(asset.mesh), options_(options), imported_(asset.bodies.empty()),
        to_camera_(camera.ToCamera()) {
    setups_.resize(mesh_.faces.size());
    for (size_t f = 0; f < mesh_.faces.size(); ++f) {
      const Eigen::Vector3i& face = mesh_.faces[f];
      const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
      FaceSetup& s = setups_[f];
      s.ax = a.fx;
      s.ay = a.fy;
      s.bax = b.fx - a.fx;
      s.bay = b.fy - a.fy;
      s.cax = c.fx - a.fx;
      s.cay = c.fy - a.fy;
      s.area = s.bax * s.cay - s.bay * s.cax;
      s.opacity = imported_ ? asset.materials[mesh_.face_material[f]].base_color[3] : asset.bodies[mesh_.face_body[f]].opacity;
      if (!imported_) {
        for (int k = 0; k < 3; ++k) s.uv[k] = mesh_.uvs[face[k]];
        const BodyTexture& tex = asset.bodies[mesh_.face_body[f]];
        const bool back = mesh_.face_back[f];
        s.roi = tex.roi;
        s.rgba = back ? &tex.back_rgba : &tex.front_rgba;
        s.labels = back ? &tex.back_labels : &tex.front_labels;
      }
    }
  }

  bool imported() const { return imported_; }
  // A body's opacity, or an imported material's alpha.
  float Opacity(int f) const { return setups_[f].opacity; }

  // Colour and part id of face f at sample (sx, sy).
  TexelRead Read(int f, int sx, int sy) const {
    const FaceSetup& s = setups_[f];
    const double px = sx + 0.5, py = sy + 0.5;
    double w1 = 0, w2 = 0;
    if (std::abs(s.area) > 1e-12) {
      w1 = ((px - s.ax) * s.cay - (py - s.ay) * s.cax) / s.area;
      w2 = (s.bax * (py - s.ay) - s.bay * (px - s.ax)) / s.area;
    }
    w1 = std::clamp(w1, 0.0, 1.0);
    w2 = std::clamp(w2, 0.0, 1.0 - w1);
    const double w0 = 1.0 - w1 - w2;
    if (imported_) return ReadImported(f, w0, w1, w2);
    const Eigen::Vector2f uv = (s.uv[0] * float(w0) + s.uv[1] * float(w1) + s.uv[2] * float(w2));
    const int tx = std::clamp(int(std::floor(uv.x())) - s.roi.x, 0, s.roi.width - 1);
    const int ty = std::clamp(int(std::floor(uv.y())) - s.roi.y, 0, s.roi.height - 1);
    const cv::Vec4b t = s.rgba->at<cv::Vec4b>(ty, tx);
    const int label = s.labels->at<uint16_t>(ty, tx);
    return {Shade(f, cv::Vec3f(t[0], t[1], t[2])), label};
  }

 private:
  struct FaceSetup {
    double ax, ay, bax, bay, cax, cay, area;  // vertex a and the edges a->b, a->c in sample space
    float opacity;
    Eigen::Vector2f uv[3];
    cv::Rect roi;
    const cv::Mat* rgba = nullptr;
    const cv::Mat* labels = nullptr;
  };

  // --shading toon: faces turned away from the camera past the threshold are darkened.
  cv::Vec3f Shade(int f, const cv::Vec3f& color) const {
    if (options_.shading != Shading::kToon) return color;
    const Eigen::Vector3i& face = mesh_.faces[f];
    const Eigen::Vector3f nrm = (mesh_.positions[face[1]] - mesh_.positions[face[0]])
                                    .cross(mesh_.positions[face[2]] - mesh_.positions[face[0]]);
    const double len = nrm.norm();
    if (len <= 0) return color;
    const double cosine = nrm.cast<double>().dot(to_camera_) / len;
    return cosine < options_.toon_threshold ? cv::Vec3f(color * float(options_.toon_darken)) : color;
  }

  // An imported mesh: material colour x vertex colour x texture (glTF's model).
  TexelRead ReadImported(int f, double w0, double w1, double w2) const {
    const Eigen::Vector3i& face = mesh_.faces[f];
    const MeshMaterial& m = asset_.materials[mesh_.face_material[f]];
    cv::Vec4f factor = m.base_color;
    if (!mesh_.colors.empty()) {
      const Eigen::Vector4f vc = mesh_.colors[face[0]] * float(w0) + mesh_.colors[face[1]] * float(w1) + mesh_.colors[face[2]] * float(w2);
      factor = factor.mul(cv::Vec4f(vc.x(), vc.y(), vc.z(), vc.w()));
    }
    cv::Vec4f c(1, 1, 1, 1);
    if (!m.texture.empty() && !mesh_.texcoords.empty()) {
      const Eigen::Vector2f tc = mesh_.texcoords[face[0]] * float(w0) + mesh_.texcoords[face[1]] * float(w1) +
                                 mesh_.texcoords[face[2]] * float(w2);
      c = SampleMaterialTexture(m, tc.x(), tc.y());
    }
    if (m.linear_factors && factor != cv::Vec4f(1, 1, 1, factor[3])) {
      // sRGB texture -> linear, times the linear factors, back to sRGB (skipped for white
      // factors, such as our own GLB's: a round trip through pow() for nothing).
      const auto to_linear = [](float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); };
      const auto to_srgb = [](float v) { return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f; };
      for (int k = 0; k < 3; ++k) c[k] = to_srgb(std::clamp(to_linear(c[k]) * factor[k], 0.f, 1.f));
    } else {
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] * factor[k], 0.f, 1.f);
    }
    return {Shade(f, cv::Vec3f(c[0], c[1], c[2]) * 255.f), m.part_label > 0 ? m.part_label : 1};
  }

  const Asset3D& asset_;
  const Mesh& mesh_;
  const RenderOptions& options_;
  bool imported_;
  Eigen::Vector3d to_camera_;
  std::vector<FaceSetup> setups_;
};

SampleLayers RasterizeLayers(const Mesh& mesh, const std::vector<ScreenVertex>& screen, const SurfaceReader& reader,
                             int n) {
  SampleLayers layers;
  layers.opaque = SampleBuffer(n);
  // Back-face culling: faces are counter-clockwise from outside, which is positive area in
  // image coordinates (y down). The mesh is closed, so culled faces are hidden anyway.
  // Imported meshes need not be closed or consistently wound: no culling, the z-buffer decides.
  const auto culled = [&](const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c) {
    return !reader.imported() && Edge(a, b, c.x, c.y) <= 0;
  };
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
    if (culled(a, b, c)) continue;
    if (reader.Opacity(int(f)) < 0.98f) {
      layers.any_clear = true;
      continue;
    }
    RasterizeTriangle(a, b, c, int(f), layers.opaque, nullptr);
  }
  if (!layers.any_clear) return layers;
  layers.clear = SampleBuffer(n);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (reader.Opacity(int(f)) >= 0.98f) continue;
    const Eigen::Vector3i& face = mesh.faces[f];
    const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
    if (culled(a, b, c)) continue;
    RasterizeTriangle(a, b, c, int(f), layers.clear, &layers.opaque);
  }
  return layers;
}

// One output pixel from its ss x ss samples: colour averaged by coverage, alpha = coverage,
// depth = the nearest sample's, label = the majority of the samples' labels (ties to the label
// seen first, in scan order).
void ResolvePixel(const SampleLayers& layers, const SurfaceReader& reader, int x, int y, int ss, int n,
                  bool keep_samples, std::vector<std::pair<int, float>>& votes, ViewRender& out) {
  cv::Vec3f sum(0, 0, 0);
  float coverage = 0, min_depth = std::numeric_limits<float>::infinity();
  votes.clear();
  auto vote = [&](int label, float weight) {
    for (auto& v : votes)
      if (v.first == label) {
        v.second += weight;
        return;
      }
    votes.emplace_back(label, weight);
  };
  for (int sy = y * ss; sy < (y + 1) * ss; ++sy) {
    for (int sx = x * ss; sx < (x + 1) * ss; ++sx) {
      const size_t idx = size_t(sy) * n + sx;
      const int fo = layers.opaque.face[idx], fc = layers.any_clear ? layers.clear.face[idx] : -1;
      if (fo < 0 && fc < 0) continue;
      cv::Vec3f color(0, 0, 0);
      float alpha = 0;
      if (fo >= 0) {
        const TexelRead r = reader.Read(fo, sx, sy);
        color = r.color;
        alpha = 1;
        min_depth = std::min(min_depth, layers.opaque.depth[idx]);
        int label = r.label;
        if (fc >= 0) {
          const TexelRead t = reader.Read(fc, sx, sy);
          const float a = reader.Opacity(fc);
          color = t.color * a + color * (1 - a);
          if (a > 0.5f) label = t.label;
          min_depth = std::min(min_depth, layers.clear.depth[idx]);
        }
        vote(label, 1);
        if (keep_samples) out.sample_labels.at<uint16_t>(sy, sx) = uint16_t(label);
      } else {
        const TexelRead t = reader.Read(fc, sx, sy);
        const float a = reader.Opacity(fc);
        color = t.color;  // straight colour; coverage carries the opacity
        alpha = a;
        vote(t.label, 1);
        if (keep_samples && a > 0.5f) out.sample_labels.at<uint16_t>(sy, sx) = uint16_t(t.label);
        min_depth = std::min(min_depth, layers.clear.depth[idx]);
      }
      sum += color * alpha;
      coverage += alpha;
    }
  }
  if (coverage <= 0) return;
  const float samples = float(ss * ss);
  const cv::Vec3f c = sum / coverage;
  out.rgba.at<cv::Vec4b>(y, x) = {cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
                                  cv::saturate_cast<uint8_t>(c[2]),
                                  cv::saturate_cast<uint8_t>(coverage / samples * 255.f)};
  out.depth.at<float>(y, x) = min_depth;
  int best = 0;
  float best_w = -1;
  for (const auto& v : votes)
    if (v.second > best_w) {
      best_w = v.second;
      best = v.first;
    }
  out.labels.at<uint16_t>(y, x) = static_cast<uint16_t>(best);
}

}  // namespace

ViewRender RenderView(const Asset3D& asset, const Camera& camera, const RenderOptions& options) {
  options.Check();
  if (IsGaussianAsset(asset)) return SplatView(asset.gaussians, camera, options);
  const int size = camera.size(), ss = options.supersample, n = size * ss;
  const std::vector<ScreenVertex> screen = ProjectVertices(asset.mesh, camera, ss);
  const SurfaceReader reader(asset, screen, camera, options);
  const SampleLayers layers = RasterizeLayers(asset.mesh, screen, reader, n);

  ViewRender out;
  out.view = camera.view();
  out.rgba = cv::Mat(size, size, CV_8UC4, cv::Scalar::all(0));
  out.labels = cv::Mat(size, size, CV_16U, cv::Scalar(0));
  out.depth = cv::Mat(size, size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  out.supersample = ss;
  if (options.keep_samples) out.sample_labels = cv::Mat(n, n, CV_16U, cv::Scalar(0));
  std::vector<std::pair<int, float>> votes;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) ResolvePixel(layers, reader, x, y, ss, n, options.keep_samples, votes, out);
  return out;
}

std::vector<ViewRender> RenderViews(const Asset3D& asset, const std::vector<ViewAngle>& views,
                                    const RenderOptions& options) {
  options.Check();
  std::vector<ViewRender> out(views.size());
  Progress progress("render: views", static_cast<int>(views.size()));
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    out[i] = RenderView(asset, CameraFor(asset, views[i]), options);
    progress.Tick();
  });
  return out;
}

}  // namespace svg360
