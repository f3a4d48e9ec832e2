// Loading a ply:/mesh: asset, mapping its labels onto the drawing's parts, normalising it and
// aligning it with the input drawing.
#include <spdlog/spdlog.h>

#include <opencv2/imgproc.hpp>
#include <set>

#include "svg360/import/import.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {

// The 24 proper rotations that map axes onto signed axes (every combination of axis flips and
// quarter turns), identity first, with a readable name ("x->-y y->x z->z").
std::vector<std::pair<Eigen::Matrix3f, std::string>> AxisRotations() {
  std::vector<std::pair<Eigen::Matrix3f, std::string>> out;
  const int perms[6][3] = {{0, 1, 2}, {1, 0, 2}, {0, 2, 1}, {2, 1, 0}, {1, 2, 0}, {2, 0, 1}};
  const char* names[] = {"x", "y", "z"};
  for (const auto& perm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3f m = Eigen::Matrix3f::Zero();
      std::string name;
      for (int col = 0; col < 3; ++col) {
        const float sign = (signs >> col) & 1 ? -1.f : 1.f;
        m(perm[col], col) = sign;  // file axis `col` goes to object axis perm[col]
        name += std::string(col ? " " : "") + names[col] + "->" + (sign < 0 ? "-" : "") + names[perm[col]];
      }
      if (m.determinant() > 0) out.emplace_back(m, name);
    }
  return out;
}

void ApplyTransform(Asset3D& asset, const Eigen::Matrix3f& rotation, float scale, const Eigen::Vector3f& offset) {
  for (Eigen::Vector3f& p : asset.mesh.positions) p = rotation * p * scale + offset;
  if (asset.gaussians.size()) asset.gaussians.Transform(rotation, scale, offset);
}

// Axis-aligned box of the geometry: mesh vertices, or the centres of Gaussians that are not
// nearly transparent (stray faint Gaussians should not set the size).
Eigen::AlignedBox3f GeometryBox(const Asset3D& asset) {
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& p : asset.mesh.positions) box.extend(p);
  const GaussianCloud& g = asset.gaussians;
  for (size_t i = 0; i < g.size(); ++i)
    if (g.opacities[i] >= 0.05f) box.extend(g.positions[i]);
  if (box.isEmpty())
    for (const Eigen::Vector3f& p : g.positions) box.extend(p);
  return box;
}

cv::Mat AlphaMask(const cv::Mat& rgba) {
  cv::Mat alpha;
  cv::extractChannel(rgba, alpha, 3);
  return alpha >= 128;
}

double MaskIou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0;
}

// Maps part names ("part-ID") or PLY labels onto the drawing's part labels.
void AssignLabels(Asset3D& asset, const Drawing& drawing, ImportReport& report) {
  std::map<std::string, int> label_of;
  for (const Part& p : drawing.parts) label_of["part-" + p.id] = p.label;
  if (!asset.materials.empty()) {
    size_t named = 0;
    for (MeshMaterial& m : asset.materials) {
      const auto it = label_of.find(m.name);
      m.part_label = it != label_of.end() ? it->second : 0;
    }
    size_t labelled_faces = 0;
    for (int m : asset.mesh.face_material) labelled_faces += asset.materials[m].part_label > 0;
    for (const MeshMaterial& m : asset.materials) named += m.part_label > 0;
    report.has_labels = labelled_faces == asset.mesh.faces.size();
    report.labels_reason = report.has_labels ? "every face's material is named part-ID after an input part"
                                             : std::to_string(named) + " materials named after input parts cover " +
                                                   std::to_string(labelled_faces) + " of " + std::to_string(asset.mesh.faces.size()) + " faces";
    if (!report.has_labels)
      for (MeshMaterial& m : asset.materials) m.part_label = 0;
  }
  GaussianCloud& g = asset.gaussians;
  if (g.size()) {
    if (g.labels.empty()) {
      report.has_labels = false;
      report.labels_reason = "the PLY has no part property";
      return;
    }
    const bool valid = std::all_of(g.labels.begin(), g.labels.end(), [&](uint16_t l) { return l >= 1 && l <= drawing.parts.size(); });
    report.has_labels = valid;
    report.labels_reason = valid ? "the PLY's part property indexes the input's parts"
                                 : "the PLY's part values do not all index the input's " + std::to_string(drawing.parts.size()) + " parts";
    if (!valid) g.labels.clear();
  }
}

// The box of the yaw-0 silhouette of `asset` seen by `camera`, in object units relative to the
// camera's centre (x right, y up): centre and size.
bool SilhouetteBox(const Asset3D& asset, const Camera& camera, Eigen::Vector2d& centre, Eigen::Vector2d& extent,
                   cv::Mat* rgba = nullptr) {
  RenderOptions quick;
  quick.supersample = 1;
  quick.keep_samples = false;
  const ViewRender r = RenderView(asset, camera, quick);
  const cv::Rect b = cv::boundingRect(AlphaMask(r.rgba));
  if (rgba) *rgba = r.rgba;
  if (b.area() == 0) return false;
  centre = {(b.x + b.width / 2.0 - camera.center_x()) / camera.scale(), (camera.center_y() - (b.y + b.height / 2.0)) / camera.scale()};
  extent = {b.width / camera.scale(), b.height / camera.scale()};
  return true;
}

// Normalises the asset into the unit cube, picks the axis rotation whose yaw-0 silhouette best
// matches the input (ties broken by colour), then scales and moves it so that its silhouette
// box matches the input's, refined once at the input's full size.
void FitToDrawing(Asset3D& asset, const Drawing& drawing, const cv::Rect& input_box, const ImportOptions& options,
                  AlignmentReport& alignment) {
  const Eigen::AlignedBox3f box = GeometryBox(asset);
  const float extent = box.sizes().maxCoeff();
  if (!(extent > 0)) throw InputError("the asset has no extent (all its points coincide)");
  ApplyTransform(asset, Eigen::Matrix3f::Identity(), 1.f / extent, -box.center() / extent);

  const int size = drawing.size(), n = options.align_size;
  const Eigen::Vector2d input_centre(input_box.x + input_box.width / 2.0, input_box.y + input_box.height / 2.0);
  const Eigen::Vector2d input_extent(input_box.width / double(size), input_box.height / double(size));
  cv::Mat input_small, input_rgba_small;
  cv::resize(drawing.raster, input_rgba_small, {n, n}, 0, 0, cv::INTER_AREA);
  cv::extractChannel(input_rgba_small, input_small, 3);
  const cv::Mat input_mask = input_small >= 128;
  // The unit cube turned any way fits a view of side n at scale 0.5 n.
  const Camera probe({0, 0}, n, 0.5 * n, n / 2.0, n / 2.0);
  // The input frame at n px: one object unit = n px, the origin at the input's box centre.
  const Camera compare({0, 0}, n, n, input_centre.x() * n / size, input_centre.y() * n / size);
  // Scale and offset that put a silhouette box (centre c, extent e) onto the input's.
  const auto fit = [&](const Eigen::Vector2d& c, const Eigen::Vector2d& e, float& s, Eigen::Vector3f& offset) {
    s = float(std::sqrt(input_extent.x() / e.x() * input_extent.y() / e.y()));
    offset = Eigen::Vector3f(float(-c.x()), float(-c.y()), 0.f) * s;
  };

  auto rotations = options.align ? AxisRotations() : std::vector<std::pair<Eigen::Matrix3f, std::string>>{{Eigen::Matrix3f::Identity(), "identity"}};
  if (options.drawing_yaw != 0) {
    // Seen from yaw D is seen from yaw 0 after the asset turns by -D about the up axis.
    const Eigen::Matrix3f turn = Eigen::AngleAxisf(float(-options.drawing_yaw * M_PI / 180), Eigen::Vector3f::UnitY()).toRotationMatrix();
    char suffix[48];
    std::snprintf(suffix, sizeof suffix, ", then drawn from yaw %g", options.drawing_yaw);
    for (auto& [matrix, name] : rotations) matrix = turn * matrix, name += suffix;
  }
  // The search looks at small silhouettes: a large cloud is thinned to every k-th Gaussian
  // (at most 65536), each grown by sqrt(k) so that the surface stays covered.
  Asset3D coarse = asset;
  const size_t count = asset.gaussians.size(), stride = (count + 65535) / 65536;
  if (stride > 1) {
    GaussianCloud thin;
    const GaussianCloud& g = asset.gaussians;
    thin.sh_degree = g.sh_degree;
    thin.sh_frame = g.sh_frame;
    const int sh = g.ShCount();
    const float grow = std::sqrt(float(stride));
    for (size_t i = 0; i < count; i += stride) {
      thin.positions.push_back(g.positions[i]);
      thin.scales.push_back(g.scales[i] * grow);
      thin.rotations.push_back(g.rotations[i]);
      thin.opacities.push_back(g.opacities[i]);
      thin.sh.insert(thin.sh.end(), g.sh.begin() + i * sh, g.sh.begin() + (i + 1) * sh);
      if (!g.labels.empty()) thin.labels.push_back(g.labels[i]);
    }
    coarse.gaussians = std::move(thin);
  }
  double best_score = -1;
  size_t best = 0;
  std::vector<std::pair<float, Eigen::Vector3f>> fits(rotations.size());
  for (size_t r = 0; r < rotations.size(); ++r) {
    Asset3D candidate = coarse;
    ApplyTransform(candidate, rotations[r].first, 1.f, Eigen::Vector3f::Zero());
    Eigen::Vector2d c, e;
    if (!SilhouetteBox(candidate, probe, c, e)) {
      alignment.candidate_ious.push_back(0);
      continue;
    }
    fit(c, e, fits[r].first, fits[r].second);
    ApplyTransform(candidate, Eigen::Matrix3f::Identity(), fits[r].first, fits[r].second);
    cv::Mat rgba;
    SilhouetteBox(candidate, compare, c, e, &rgba);
    const cv::Mat mask = AlphaMask(rgba);
    const double iou = MaskIou(mask, input_mask);
    alignment.candidate_ious.push_back(iou);
    // Colour agreement on the overlap breaks near-ties (a symmetric outline seen from the back).
    cv::Mat diff;
    cv::absdiff(rgba, input_rgba_small, diff);
    const cv::Scalar mean = cv::mean(diff, mask & input_mask);
    const double score = iou - 0.25 * (mean[0] + mean[1] + mean[2]) / (3 * 255.0);
    if (score > best_score + 1e-9) best_score = score, best = r;
  }
  if (best_score < 0) throw InputError("the asset renders nothing at the front view");
  ApplyTransform(asset, rotations[best].first, 1.f, Eigen::Vector3f::Zero());
  ApplyTransform(asset, Eigen::Matrix3f::Identity(), fits[best].first, fits[best].second);
  // Refine at the input's size, where a pixel of the box is a smaller share of it.
  const Camera full({0, 0}, size, size, input_centre.x(), input_centre.y());
  Eigen::Vector2d c, e;
  float s = 1;
  Eigen::Vector3f offset;
  if (SilhouetteBox(asset, full, c, e)) {
    fit(c, e, s, offset);
    ApplyTransform(asset, Eigen::Matrix3f::Identity(), s, offset);
  }
  alignment.rotation = rotations[best].first;
  alignment.rotation_name = rotations[best].second;
  alignment.scale = fits[best].first * s / extent;
}

}  // namespace

LifterSpec ParseLifter(const std::string& text) {
  LifterSpec spec;
  if (text == "inflate") return spec;
  const size_t colon = text.find(':');
  const std::string kind = colon == std::string::npos ? text : text.substr(0, colon);
  if (colon == std::string::npos || colon + 1 == text.size()) {
    throw InputError("--lifter: expected 'inflate', 'ply:FILE', 'mesh:FILE' or 'views:DIR', got '" + text + "'");
  }
  spec.path = text.substr(colon + 1);
  if (kind == "ply") spec.kind = LifterKind::kPly;
  else if (kind == "mesh") spec.kind = LifterKind::kMesh;
  else if (kind == "views") spec.kind = LifterKind::kViews;
  else throw InputError("--lifter: unknown kind '" + kind + "' (expected ply, mesh or views)");
  return spec;
}

std::string ToString(const LifterSpec& spec) {
  switch (spec.kind) {
    case LifterKind::kInflate: return "inflate";
    case LifterKind::kPly: return "ply:" + spec.path.string();
    case LifterKind::kMesh: return "mesh:" + spec.path.string();
    case LifterKind::kViews: return "views:" + spec.path.string();
  }
  return "?";
}

void ImportOptions::Check() const {
  CheckOption(align_size >= 32 && align_size <= 1024, "align size", "must be 32 to 1024");
  CheckOption(warn_iou >= 0 && warn_iou <= 1, "warn IoU", "must be in [0, 1]");
  CheckOption(drawing_yaw >= -180 && drawing_yaw <= 180, "--drawing-yaw", "must be -180 to 180 degrees");
}

nlohmann::json AlignmentReport::ToJson() const {
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) m.push_back({rotation(r, 0), rotation(r, 1), rotation(r, 2)});
  return {{"rotation", m}, {"rotation_name", rotation_name}, {"own_frame", own_frame}, {"silhouette_iou", iou}, {"scale", scale},
          {"candidate_ious", candidate_ious}, {"low_iou", low_iou}};
}

nlohmann::json ImportReport::ToJson() const {
  nlohmann::json j = {{"lifter", ToString(lifter)}, {"kind", kind}, {"has_labels", has_labels}, {"labels", labels_reason},
                      {"alignment", alignment.ToJson()}};
  if (kind == "gaussians") {
    j["gaussians"] = gaussians;
    j["ply"] = {{"format", ply.format}, {"sh_degree", ply.sh_degree}, {"axes", ToString(ply.axes)}, {"axes_reason", ply.axes_reason}};
  } else if (kind == "mesh") {
    j["vertices"] = vertices, j["faces"] = faces, j["materials"] = materials;
  }
  return j;
}

Asset3D ImportAsset(const LifterSpec& spec, const Drawing& drawing, const ImportOptions& options, ImportReport* report_out) {
  options.Check();
  ImportReport report;
  report.lifter = spec;
  Asset3D asset;
  bool own = false;
  if (spec.kind == LifterKind::kPly) {
    if (!std::filesystem::is_regular_file(spec.path)) throw InputError(spec.path.string() + ": no such file");
    asset.gaussians = ReadGaussianPly(spec.path, options.axes, &report.ply);
    own = report.ply.written_by_svg360;
    report.kind = "gaussians";
    report.gaussians = asset.gaussians.size();
  } else if (spec.kind == LifterKind::kMesh) {
    asset = ReadMeshAsset(spec.path, &own);
    report.kind = "mesh";
    report.vertices = asset.mesh.positions.size();
    report.faces = asset.mesh.faces.size();
    report.materials = asset.materials.size();
  } else {
    throw std::logic_error("ImportAsset: not a ply: or mesh: lifter");
  }
  AssignLabels(asset, drawing, report);
  asset.has_labels = report.has_labels;

  const bool own_frame = options.trust_own_frame && own;
  const int size = drawing.size();
  cv::Mat alpha;
  cv::extractChannel(drawing.raster, alpha, 3);
  const cv::Rect input_box = cv::boundingRect(alpha);
  if (input_box.area() == 0) throw InputError("the input drawing is empty: nothing to align the asset with");
  const Eigen::Vector2d input_center(input_box.x + input_box.width / 2.0, input_box.y + input_box.height / 2.0);
  AlignmentReport alignment;
  alignment.own_frame = own_frame;
  if (own_frame) {
    alignment.rotation_name = "identity (svg360 wrote the file: its own object units)";
    if (options.drawing_yaw != 0) spdlog::warn("import: {} is in its drawing's own frame; --drawing-yaw is not applied", spec.path.string());
  } else {
    FitToDrawing(asset, drawing, input_box, options, alignment);
  }
  // The result at the input's size: its yaw-0 silhouette against the input's alpha.
  {
    RenderOptions quick;
    quick.supersample = 1;
    quick.keep_samples = false;
    const Camera view({0, 0}, size, size, input_center.x(), input_center.y());
    alignment.iou = MaskIou(AlphaMask(RenderView(asset, view, quick).rgba), alpha >= 128);
  }
  alignment.low_iou = alignment.iou < options.warn_iou;
  if (alignment.low_iou) {
    spdlog::warn("{}: best yaw-0 silhouette IoU against the input is {:.2f} (< {:.2f}): the asset does not look like the input",
                 spec.path.string(), alignment.iou, options.warn_iou);
  }
  spdlog::info("import: {} aligned by {} (silhouette IoU {:.3f})", spec.path.string(), alignment.rotation_name, alignment.iou);

  // Object units and the input frame, as the inflated lifter leaves them.
  asset.size = size;
  asset.view_size = size;
  asset.scale = size;
  asset.input_center = input_center;
  asset.center = input_center;
  asset.bounding_radius = BoundingRadius(asset);
  report.alignment = alignment;
  if (report_out) *report_out = report;
  return asset;
}

}  // namespace svg360
