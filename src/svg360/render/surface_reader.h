// What a sample of a view shows (internal to render/): the asset's surface read through a
// per-face record gathered once per view (texture plane, opacity, the one texel value a face
// shows everywhere), and the texel words the rasterizer writes per sample.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "svg360/render/fast_math.h"
#include "svg360/render/raster_tiles.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/error.h"

namespace svg360::raster {

// A texel value, colour and part id, as one comparable word (never 0): FaceTexels::value.
inline uint64_t PackTexel(const cv::Vec4b& rgba, uint16_t label) {
  uint32_t color;
  std::memcpy(&color, rgba.val, sizeof color);
  return (uint64_t{1} << 48) | (uint64_t{label} << 32) | color;
}
inline cv::Vec4b TexelColor(uint64_t texel) {
  cv::Vec4b rgba;
  const uint32_t color = uint32_t(texel);
  std::memcpy(rgba.val, &color, sizeof color);
  return rgba;
}
inline uint16_t TexelLabel(uint64_t texel) { return uint16_t(texel >> 32); }

struct TexelRead {
  cv::Vec3f color;
  int label;
  float alpha = 1.f;  // the texel's own alpha (0..1), read for a body that fades
};

// Texture lookup at (u, v) in 0..1 (v down), wrapping as glTF's default sampler does.
cv::Vec4f SampleMaterialTexture(const MeshMaterial& m, float u, float v);

// What the renderer reads of a surface: per face, everything a sample needs (barycentric set-up,
// texture coordinates, texture, opacity) gathered once per view, so the per-sample read touches
// one record instead of the face, three vertices, three uvs and the body.
class SurfaceReader {
 public:
  SurfaceReader(const Asset3D& asset, const std::vector<ScreenVertex>& screen, const VisibleFaces& visible,
                const Camera& camera, const RenderOptions& options, const FaceTexels& texels)
      : asset_(asset), mesh_(asset.mesh), options_(options), imported_(asset.bodies.empty()),
        to_camera_(camera.ToCamera()) {
    setups_.resize(visible.face.size());
    if (imported_) triangles_.resize(visible.face.size());
    regions_ = TextureRegions(asset);
    solid_.assign(visible.face.size(), 0);
    words_.resize(visible.face.size());
    distinct_ = &texels.distinct;
    CheckInvariant(visible.face.size() < size_t(kSolidWord) && texels.distinct.size() < size_t(kSolidWord),
                   "SurfaceReader: too many faces for the sample words");
    for (size_t slot = 0; slot < visible.face.size(); ++slot) {
      const int f = visible.face[slot];
      const Eigen::Vector3i& face = mesh_.faces[f];
      const ScreenVertex &a = screen[face[0]], &b = screen[face[1]], &c = screen[face[2]];
      FaceSetup& s = setups_[slot];
      s.face = f;
      s.opacity = FaceOpacity(asset, f);
      if (FaceFades(asset, f)) {
        if (fades_.empty()) fades_.assign(visible.face.size(), 0);
        fades_[slot] = 1;
      }
      ScreenTriangle triangle;
      triangle.ax = a.fx;
      triangle.ay = a.fy;
      triangle.bax = b.fx - a.fx;
      triangle.bay = b.fy - a.fy;
      triangle.cax = c.fx - a.fx;
      triangle.cay = c.fy - a.fy;
      triangle.area = triangle.bax * triangle.cay - triangle.bay * triangle.cax;
      if (imported_) {
        triangles_[slot] = triangle;
      } else {
        const TextureRegion& region = regions_[size_t(mesh_.face_body[f]) * 2 + (mesh_.face_back[f] ? 1 : 0)];
        s.texture = PlaneOf(triangle, mesh_.uvs[face[0]], mesh_.uvs[face[1]], mesh_.uvs[face[2]], region);
        // SolidFaceTexels allows half a texel past the face's texture triangle; a sample the
        // fixed-point edges count inside lies within 1/256 sample of the face, which moves its
        // texel by at most that much unless the face is a sliver seen edge-on.
        const TexturePlane& t = s.texture;
        if (std::abs(t.ux) + std::abs(t.uy) < 64 && std::abs(t.vx) + std::abs(t.vy) < 64)
          solid_[slot] = texels.value[size_t(f)];
      }
      words_[slot] = solid_[slot] ? kSolidWord | int(texels.index[size_t(f)]) : int(slot);
    }
  }

  // The opacity of the face in `slot` (VisibleFaces).
  float Opacity(int slot) const { return setups_[slot].opacity; }
  // The opacity of texel `t` on the face in `slot`: its part's where the asset lists them
  // (Asset3D::part_opacity), else the face's; on a body that fades, times the texel's alpha.
  float TexelOpacity(int slot, const TexelRead& t) const {
    const std::vector<float>& table = asset_.part_opacity;
    const float opacity = t.label > 0 && size_t(t.label) < table.size() ? table[size_t(t.label)] : setups_[slot].opacity;
    return Fades(slot) ? opacity * t.alpha : opacity;
  }

  // Whether the face in `slot` belongs to a body that fades (BodyTexture::fades).
  bool Fades(int slot) const { return !fades_.empty() && fades_[size_t(slot)]; }

  // The value (PackTexel) the face in `slot` shows everywhere, or 0 where it shows several.
  uint64_t SolidTexel(int slot) const { return solid_[slot]; }
  // The one texel value (PackTexel) the face in `slot` shows over the n x n samples from
  // (sx, sy), or 0 where it shows several.
  uint64_t TexelOver(int slot, int sx, int sy, int n) const {
    if (solid_[slot]) return solid_[slot];  // the same everywhere on the face
    const cv::Vec4b* rgba;
    uint16_t label;
    return setups_[slot].texture.UniformOver(sx, sy, n, rgba, label) ? PackTexel(*rgba, label) : 0;
  }
  // What the opaque pass writes per sample on the raw path (RenderView): the face's slot, or,
  // for a face that shows one texel value everywhere, kSolidWord | that value's index in
  // FaceTexels::distinct. Faces showing the same value write the same word, so a pixel whose
  // covered samples all carry one solid word is that value: no distinct-face search and no
  // per-face lookup (most pixels straddle mesh edges inside a flat part).
  static constexpr int kSolidWord = 1 << 30;
  const std::vector<int>& Words() const { return words_; }
  uint64_t SolidValue(int word) const { return (*distinct_)[size_t(word - kSolidWord)]; }
  // TexelOver for a sample word (a slot or a solid word).
  uint64_t TexelOverWord(int word, int sx, int sy, int n) const {
    return word >= kSolidWord ? SolidValue(word) : TexelOver(word, sx, sy, n);
  }

  // Whether RawTexel is the whole read: our own bodies, flat shading.
  bool ReadsRawTexels() const { return !imported_ && options_.shading == Shading::kFlat; }
  // The texel of the face in `slot` at sample (sx, sy) (our bodies): its RGBA and part id.
  void RawTexel(int slot, int sx, int sy, const cv::Vec4b*& rgba, uint16_t& label) const {
    setups_[slot].texture.Read(sx, sy, rgba, label);
  }

  // Colour and part id of the face in `slot` at sample (sx, sy).
  TexelRead Read(int slot, int sx, int sy) const {
    const FaceSetup& s = setups_[slot];
    const double px = sx + 0.5, py = sy + 0.5;
    if (imported_) return ReadImported(s.face, triangles_[size_t(slot)], px, py);
    const cv::Vec4b* t;
    uint16_t label;
    RawTexel(slot, sx, sy, t, label);
    return {Shade(s.face, cv::Vec3f((*t)[0], (*t)[1], (*t)[2])), label, (*t)[3] / 255.f};
  }

 private:
  // Our bodies' texture over one face: texel coordinates are affine in the sample indices on a
  // flat triangle under an orthographic camera, so a sample's texel is two multiply-adds per
  // axis from its index (the barycentric blend with two divisions per sample was the single
  // largest cost of a render).
  // One body sheet's texture: its region (texel coordinates) and images, shared by its faces.
  struct TextureRegion {
    int x0 = 0, y0 = 0, width = 1, height = 1;
    const cv::Vec4b* rgba = nullptr;
    const uint16_t* labels = nullptr;
    size_t rgba_stride = 0, label_stride = 0;  // elements per row
  };
  // Per body, its front (2 b) and back (2 b + 1) sheet's region.
  static std::vector<TextureRegion> TextureRegions(const Asset3D& asset) {
    std::vector<TextureRegion> regions;
    for (const BodyTexture& body : asset.bodies)
      for (const bool back : {false, true}) {
        const cv::Mat &rgba = back ? body.back_rgba : body.front_rgba, &labels = back ? body.back_labels : body.front_labels;
        TextureRegion r;
        r.x0 = body.roi.x;
        r.y0 = body.roi.y;
        r.width = body.roi.width;
        r.height = body.roi.height;
        r.rgba = rgba.ptr<cv::Vec4b>();
        r.labels = labels.ptr<uint16_t>();
        r.rgba_stride = rgba.step / sizeof(cv::Vec4b);
        r.label_stride = labels.step / sizeof(uint16_t);
        regions.push_back(r);
      }
    return regions;
  }
  // A face's plane, 56 bytes with the region shared: with the face and opacity one cache line
  // per face (the full region per face made the setups 176 bytes, three lines, and 6 MB a view).
  struct TexturePlane {
    double u0 = 0, ux = 0, uy = 0, v0 = 0, vx = 0, vy = 0;  // texel coordinates at sample (0, 0), per sample step
    const TextureRegion* region = nullptr;
    // The texel sample (sx, sy) shows (clamped into the region): its colour and part id.
    void Read(int sx, int sy, const cv::Vec4b*& color, uint16_t& label) const {
      const auto& [x0, y0, width, height, rgba, labels, rgba_stride, label_stride] = *region;
      const int tx = std::clamp(FloorIndex(u0 + ux * sx + uy * sy) - x0, 0, width - 1);
      const int ty = std::clamp(FloorIndex(v0 + vx * sx + vy * sy) - y0, 0, height - 1);
      color = rgba + size_t(ty) * rgba_stride + size_t(tx);
      label = labels[size_t(ty) * label_stride + size_t(tx)];
    }
    // Whether the n x n samples from (sx, sy) all show one texel value (colour and part id),
    // and which. The texel coordinates are affine in the sample indices, so the samples' texels
    // lie within the span of the four corner samples' (floor and the clamp are monotone); where
    // that span is at most 2 x 2 texels of one value, every sample reads that value. Flat
    // icons are mostly such areas: four reads instead of n^2 (the resolve's largest cost).
    bool UniformOver(int sx, int sy, int n, const cv::Vec4b*& color, uint16_t& label) const {
      const auto& [x0, y0, width, height, rgba, labels, rgba_stride, label_stride] = *region;
      int tx0 = std::numeric_limits<int>::max(), tx1 = -1, ty0 = tx0, ty1 = -1;
      for (int corner = 0; corner < 4; ++corner) {
        const int x = sx + (corner & 1) * (n - 1), y = sy + (corner >> 1) * (n - 1);
        const int tx = std::clamp(FloorIndex(u0 + ux * x + uy * y) - x0, 0, width - 1);
        const int ty = std::clamp(FloorIndex(v0 + vx * x + vy * y) - y0, 0, height - 1);
        tx0 = std::min(tx0, tx);
        tx1 = std::max(tx1, tx);
        ty0 = std::min(ty0, ty);
        ty1 = std::max(ty1, ty);
      }
      if (tx1 - tx0 > 1 || ty1 - ty0 > 1) return false;
      color = rgba + size_t(ty0) * rgba_stride + size_t(tx0);
      label = labels[size_t(ty0) * label_stride + size_t(tx0)];
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          if (rgba[size_t(ty) * rgba_stride + size_t(tx)] != *color || labels[size_t(ty) * label_stride + size_t(tx)] != label)
            return false;
      return true;
    }
  };
  struct FaceSetup {
    TexturePlane texture;  // our bodies
    int face;
    float opacity;
  };
  static_assert(sizeof(FaceSetup) <= 64, "a face's setup fits one cache line");
  // A face on screen: vertex a and the edges a->b, a->c in sample space.
  struct ScreenTriangle {
    double ax = 0, ay = 0, bax = 0, bay = 0, cax = 0, cay = 0, area = 0;
  };

  // The plane through the three vertices' texture coordinates, in sample indices (sample
  // (sx, sy) is at sx + 0.5, sy + 0.5).
  static TexturePlane PlaneOf(const ScreenTriangle& s, const Eigen::Vector2f& t0, const Eigen::Vector2f& t1,
                              const Eigen::Vector2f& t2, const TextureRegion& region) {
    TexturePlane p;
    if (std::abs(s.area) > 1e-12) {
      const double du1 = double(t1.x()) - t0.x(), du2 = double(t2.x()) - t0.x();
      const double dv1 = double(t1.y()) - t0.y(), dv2 = double(t2.y()) - t0.y();
      // d w1 / d(x, y) = (cay, -cax) / area, d w2 / d(x, y) = (-bay, bax) / area.
      p.ux = (s.cay * du1 - s.bay * du2) / s.area;
      p.uy = (s.bax * du2 - s.cax * du1) / s.area;
      p.vx = (s.cay * dv1 - s.bay * dv2) / s.area;
      p.vy = (s.bax * dv2 - s.cax * dv1) / s.area;
    }
    p.u0 = t0.x() + p.ux * (0.5 - s.ax) + p.uy * (0.5 - s.ay);
    p.v0 = t0.y() + p.vx * (0.5 - s.ax) + p.vy * (0.5 - s.ay);
    p.region = &region;
    return p;
  }

  // Barycentric weights of sample centre (px, py), clamped into the face.
  static void Barycentrics(const ScreenTriangle& s, double px, double py, double& w0, double& w1, double& w2) {
    w1 = w2 = 0;
    if (std::abs(s.area) > 1e-12) {
      w1 = ((px - s.ax) * s.cay - (py - s.ay) * s.cax) / s.area;
      w2 = (s.bax * (py - s.ay) - s.bay * (px - s.ax)) / s.area;
    }
    w1 = std::clamp(w1, 0.0, 1.0);
    w2 = std::clamp(w2, 0.0, 1.0 - w1);
    w0 = 1.0 - w1 - w2;
  }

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
  TexelRead ReadImported(int f, const ScreenTriangle& s, double px, double py) const {
    double w0, w1, w2;
    Barycentrics(s, px, py, w0, w1, w2);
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
  std::vector<uint8_t> fades_;  // per slot: its body fades (empty: none does)
  const Mesh& mesh_;
  const RenderOptions& options_;
  bool imported_;
  Eigen::Vector3d to_camera_;
  std::vector<FaceSetup> setups_;
  std::vector<ScreenTriangle> triangles_;  // per slot, imported meshes only (barycentrics)
  std::vector<TextureRegion> regions_;     // TextureRegions(asset): the planes point into it
  // Per slot, the value (PackTexel) the face shows everywhere (FaceTexels), else 0: apart from
  // the 64-byte setups (176 before their regions were shared), which the resolve's per-pixel
  // lookups missed in cache.
  std::vector<uint64_t> solid_;
  std::vector<int> words_;                         // per slot: see Words()
  const std::vector<uint64_t>* distinct_ = nullptr;  // FaceTexels::distinct
};

}  // namespace svg360::raster
