#include "svg360/import/import.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "svg360/color/color.h"
#include "svg360/lift/export.h"
#include "svg360/lift/gaussian_ply.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/render/rasterizer.h"
#include "svg360/util/error.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

namespace fs = std::filesystem;

// The bundled example, lifted once at 512 px (the size of the default pipeline).
struct Lifted {
  Drawing drawing;
  Asset3D asset;
};
const Lifted& Dolphin() {
  static const Lifted lifted = [] {
    Lifted l;
    InputOptions input;
    l.drawing = LoadDrawing(testing::SourceDir() / "examples" / "dolphin.svg", input);
    l.asset = InflateDrawing(l.drawing, InflateOptions{});
    FitFrame(l.asset, FrameMode::kFit);
    return l;
  }();
  return lifted;
}

const std::vector<ViewAngle> kViews = {{0, 0}, {90, 0}, {45, 45}, {180, 0}, {0, -90}, {225, 0}};

struct Agreement {
  double within_1px = 0;  // share of both silhouettes within 1 px of the other's
  double iou = 0, mean_delta_e = 0;
};
// Alpha (>= 50 %) IoU of two renders and the mean CIEDE2000 over the pixels both cover.
Agreement Compare(const cv::Mat& a, const cv::Mat& b) {
  int64_t inter = 0, uni = 0;
  double delta = 0;
  std::vector<Rgb> ca, cb;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec4b p = a.at<cv::Vec4b>(y, x), q = b.at<cv::Vec4b>(y, x);
      const bool in_a = p[3] >= 128, in_b = q[3] >= 128;
      uni += in_a || in_b;
      if (in_a && in_b) {
        ++inter;
        ca.push_back({p[0], p[1], p[2]});
        cb.push_back({q[0], q[1], q[2]});
      }
    }
  const std::vector<Lab> la = ToLab(ca), lb = ToLab(cb);
  for (size_t i = 0; i < la.size(); ++i) delta += DeltaE2000(la[i], lb[i]);
  return {MaskAgreementWithin(AlphaMask(a), AlphaMask(b), 1), uni ? double(inter) / uni : 0,
          la.empty() ? 0 : delta / la.size()};
}

// Renders `imported` in the direct asset's frame (both are in object units aligned with the
// input) and compares every test view with the direct render. `recentre_depth`: the direct
// asset moved along z so that its box is centred there, as a foreign asset's import is.
// `min_within_1px` (when > 0): the least share of both silhouettes within 1 px of the other.
void ExpectRendersMatch(Asset3D imported, double min_iou, double max_delta_e, bool recentre_depth = false,
                        SplatFilter filter = SplatFilter::kAntialiased, double min_within_1px = 0) {
  Asset3D direct = Dolphin().asset;
  if (recentre_depth) {
    Eigen::AlignedBox3f box;
    for (const Eigen::Vector3f& p : direct.mesh.positions) box.extend(p);
    for (Eigen::Vector3f& p : direct.mesh.positions) p.z() -= box.center().z();
  }
  imported.scale = direct.scale;
  imported.center = direct.center;
  RenderOptions options;
  RenderOptions splat = options;
  splat.splat_filter = filter;
  double worst_iou = 1, worst_delta_e = 0, worst_within = 1;
  for (const ViewAngle& v : kViews) {
    const ViewRender a = RenderView(direct, CameraFor(direct, v), options);
    const ViewRender b = RenderView(imported, CameraFor(imported, v), splat);
    const Agreement agreement = Compare(a.rgba, b.rgba);
    EXPECT_GE(agreement.iou, min_iou) << "yaw " << v.yaw << " pitch " << v.pitch;
    EXPECT_GE(agreement.within_1px, min_within_1px) << "yaw " << v.yaw << " pitch " << v.pitch;
    EXPECT_LE(agreement.mean_delta_e, max_delta_e) << "yaw " << v.yaw << " pitch " << v.pitch;
    worst_iou = std::min(worst_iou, agreement.iou);
    worst_within = std::min(worst_within, agreement.within_1px);
    worst_delta_e = std::max(worst_delta_e, agreement.mean_delta_e);
  }
  std::printf("  %zu views: worst silhouette IoU %.4f, within 1 px %.4f, worst mean dE00 %.3f\n", kViews.size(),
              worst_iou, worst_within, worst_delta_e);
}

Asset3D Import(const std::string& spec, ImportReport* report, ImportOptions options = {}) {
  Asset3D asset = ImportAsset(ParseLifter(spec), Dolphin().drawing, options, report);
  FitFrame(asset, FrameMode::kFit);
  return asset;
}

TEST(Import, OurGaussianPlyRoundTripsToTheDirectRender) {
  const fs::path ply = testing::TempDir("import_ply") / "dolphin.ply";
  ExportGaussiansPly(Dolphin().asset, ply, 200000);
  ImportReport report;
  const Asset3D asset = Import("ply:" + ply.string(), &report);
  EXPECT_TRUE(report.ply.written_by_svg360);
  EXPECT_TRUE(report.has_labels) << report.labels_reason;
  EXPECT_TRUE(report.alignment.own_frame);
  EXPECT_GE(report.alignment.iou, 0.98);
  EXPECT_GT(asset.gaussians.size(), 150000u);
  // The dolphin is round and capped in depth since issue 16 (0.70 of its round depth): seen from
  // the side (yaw 90) it is a narrow silhouette, where a one-pixel boundary error costs more IoU
  // than it did on the fatter lift (0.977 there on 2026-12-17). So the boundary is checked as
  // such: nearly all of both silhouettes within 1 px of the other.
  ExpectRendersMatch(asset, 0.97, 2.0, false, SplatFilter::kAntialiased, 0.995);
  // The reference filter's 0.3 px^2 dilates the folds where the discs are seen edge-on by about
  // a pixel: still close, which is what a foreign file fitted under that filter gets.
  ExpectRendersMatch(asset, 0.955, 2.0, false, SplatFilter::kReference, 0.99);
}

TEST(Import, OurGlbRoundTripsExactlyAndKeepsThePartIds) {
  const fs::path glb = testing::TempDir("import_glb") / "dolphin.glb";
  ExportMesh(Dolphin().asset, Dolphin().drawing, glb);
  ImportReport report;
  const Asset3D asset = Import("mesh:" + glb.string(), &report);
  EXPECT_TRUE(report.has_labels) << report.labels_reason;
  EXPECT_EQ(report.faces, Dolphin().asset.mesh.faces.size());
  ExpectRendersMatch(asset, 0.999, 0.05);
  // Faces carry the part their centre shows: view 0's labels agree with the direct render's
  // almost everywhere (they differ only where a triangle straddles a decal's edge).
  const ViewRender a = RenderView(Dolphin().asset, CameraFor(Dolphin().asset, {0, 0}), RenderOptions{});
  const ViewRender b = RenderView(asset, CameraFor(asset, {0, 0}), RenderOptions{});
  const double same = double(cv::countNonZero((a.labels == b.labels) & (a.labels != 0))) / cv::countNonZero(a.labels != 0);
  EXPECT_GE(same, 0.98);
}

TEST(Import, OurObjRoundTripsWithFlatPartColours) {
  const fs::path obj = testing::TempDir("import_obj") / "dolphin.obj";
  ExportMesh(Dolphin().asset, Dolphin().drawing, obj);
  ImportReport report;
  const Asset3D asset = Import("mesh:" + obj.string(), &report);
  EXPECT_TRUE(report.has_labels) << report.labels_reason;
  // One flat colour per part (the OBJ has no texture): same silhouette; colours differ only
  // where a triangle straddles a part boundary.
  ExpectRendersMatch(asset, 0.999, 2.0);
}

// Gaussians of our asset turned by `rotation` and scaled, written as a foreign file would be
// (no svg360 comment), with `axes` undone so that the reader's convention brings them back.
fs::path ForeignPly(const std::string& name, const Eigen::Matrix3f& rotation, float scale, PlyAxes axes) {
  GaussianCloud g = GaussiansFromAsset(Dolphin().asset, 100000);
  g.labels.clear();
  g.Transform(PlyAxesToObject(axes).transpose() * rotation, scale, Eigen::Vector3f(0.3f, -1.2f, 2.f));
  const fs::path dir = testing::TempDir("import_" + name), ours = dir / "ours.ply", foreign = dir / (name + ".ply");
  WriteGaussianPly(g, ours);
  // Drop the comment line that marks the file as ours.
  std::ifstream in(ours, std::ios::binary);
  std::string data((std::istreambuf_iterator<char>(in)), {});
  const size_t comment = data.find("comment svg360");
  data.erase(comment, data.find('\n', comment) + 1 - comment);
  std::ofstream(foreign, std::ios::binary) << data;
  return foreign;
}

TEST(Import, AlignmentFindsTheAxisRotationOfAForeignAsset) {
  // Lying on its back: y (up) went to -z, z (toward the viewer) to +y; 3.7 times larger.
  Eigen::Matrix3f turn;
  turn << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const fs::path ply = ForeignPly("foreign", turn, 3.7f, PlyAxes::kInria);
  ImportOptions options;
  options.axes = PlyAxes::kInria;
  ImportReport report;
  const Asset3D asset = Import("ply:" + ply.string(), &report, options);
  EXPECT_FALSE(report.ply.written_by_svg360);
  EXPECT_FALSE(report.alignment.own_frame);
  EXPECT_FALSE(report.has_labels);
  EXPECT_TRUE((report.alignment.rotation * turn).isIdentity(1e-6)) << report.alignment.rotation_name;
  EXPECT_GE(report.alignment.iou, 0.97);
  EXPECT_EQ(report.alignment.candidate_ious.size(), 24u);
  EXPECT_NEAR(report.alignment.scale, 1 / 3.7, 0.01 / 3.7);
  // The turntable views agree with the direct render turning about the box centre (a foreign
  // asset's axis: nothing says where the inflated asset's origin was).
  ExpectRendersMatch(asset, 0.97, 2.0, /*recentre_depth=*/true);
}

TEST(Import, TrellisAxesAreDetectedForForeignFiles) {
  const fs::path ply = ForeignPly("trellis", Eigen::Matrix3f::Identity(), 0.8f, PlyAxes::kTrellis);
  ImportReport report;
  Import("ply:" + ply.string(), &report);
  EXPECT_EQ(report.ply.axes, PlyAxes::kTrellis);
  EXPECT_TRUE(report.alignment.rotation.isIdentity(1e-6)) << report.alignment.rotation_name;
  EXPECT_GE(report.alignment.iou, 0.97);
}

TEST(Import, ViewsFolderRoundTripsColoursDepthAndCameras) {
  const Asset3D& direct = Dolphin().asset;
  std::vector<ViewRender> renders;
  for (const ViewAngle& v : kViews) renders.push_back(RenderView(direct, CameraFor(direct, v), RenderOptions{}));
  // View 0 is not written first: the reader must put it first.
  std::swap(renders[0], renders[2]);
  const fs::path dir = testing::TempDir("import_views") / "views";
  WriteViewsFolder(dir, renders, direct.scale, direct.center);
  const ImportedViews views = ReadViewsFolder(dir);
  ASSERT_EQ(views.views.size(), kViews.size());
  EXPECT_EQ(views.views[0].yaw, 0);
  EXPECT_EQ(views.views[0].pitch, 0);
  EXPECT_TRUE(views.has_depth);
  EXPECT_TRUE(views.has_frame);
  const Asset3D frame = ViewsFrame(views, Dolphin().drawing, nullptr);
  EXPECT_NEAR(frame.scale, direct.scale, 1e-9);
  // The input's centre from the silhouettes' boxes: within a pixel of the lifter's.
  EXPECT_NEAR(frame.input_center.x(), direct.input_center.x(), 1.0);
  EXPECT_NEAR(frame.input_center.y(), direct.input_center.y(), 1.0);
  const ViewRender& front = renders[2];
  EXPECT_EQ(cv::norm(views.renders[0].rgba, front.rgba, cv::NORM_INF), 0);
  // Depth: 16 bits over the family's range, in pixels, back in object units.
  double worst = 0;
  for (int y = 0; y < front.depth.rows; ++y)
    for (int x = 0; x < front.depth.cols; ++x) {
      const float d = front.depth.at<float>(y, x), e = views.renders[0].depth.at<float>(y, x) / float(frame.scale);
      ASSERT_EQ(std::isfinite(d), std::isfinite(e));
      if (std::isfinite(d)) worst = std::max(worst, double(std::abs(d - e)) * frame.scale);
    }
  EXPECT_LT(worst, 0.05);  // pixels
}

// ---- Bad files: a clear InputError naming the file, never a crash.

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

const char* kGaussianHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
    "property float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\nproperty float opacity\nproperty float scale_0\n"
    "property float scale_1\nproperty float scale_2\nproperty float rot_0\nproperty float rot_1\nproperty float rot_2\n"
    "property float rot_3\nend_header\n";

fs::path WritePly(const std::string& name, const std::string& header, const std::vector<float>& values) {
  const fs::path path = testing::TempDir("import_bad") / name;
  std::ofstream out(path, std::ios::binary);
  out << header;
  out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
  return path;
}

std::string Header(int n) {
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer, kGaussianHeader, n);
  return buffer;
}

std::vector<float> GoodVertex() { return {0, 0, 0, 0.5f, 0.5f, 0.5f, 2, -4, -4, -4, 1, 0, 0, 0}; }

TEST(Import, BadGaussianPlysAreRefusedWithTheirReason) {
  const auto read = [](const fs::path& p) { return ErrorOf([&] { ReadGaussianPly(p, PlyAxes::kDetect); }); };
  // A good one first, so that the failures below are about what each changes.
  std::vector<float> two = GoodVertex();
  const std::vector<float> one = GoodVertex();
  two.insert(two.end(), one.begin(), one.end());
  EXPECT_EQ(ReadGaussianPly(WritePly("good.ply", Header(2), two), PlyAxes::kDetect).size(), 2u);

  std::string e = read(WritePly("truncated.ply", Header(2), GoodVertex()));
  EXPECT_NE(e.find("truncated.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("claims 2 vertices"), std::string::npos) << e;
  e = read(WritePly("huge_count.ply", Header(2000000000), GoodVertex()));
  EXPECT_NE(e.find("claims"), std::string::npos) << e;
  e = read(WritePly("empty.ply", Header(0), {}));
  EXPECT_NE(e.find("0 vertices"), std::string::npos) << e;
  std::vector<float> nan = GoodVertex();
  nan[1] = std::nanf("");
  e = read(WritePly("nan.ply", Header(1), nan));
  EXPECT_NE(e.find("vertex 0 property 'y' is not finite"), std::string::npos) << e;
  std::vector<float> far = GoodVertex();
  far[0] = 1e30f;
  EXPECT_NE(read(WritePly("far.ply", Header(1), far)).find("beyond"), std::string::npos);
  std::vector<float> big_scale = GoodVertex();
  big_scale[8] = 80;
  EXPECT_NE(read(WritePly("scale.ply", Header(1), big_scale)).find("log scale"), std::string::npos);
  std::vector<float> zero_q = GoodVertex();
  zero_q[10] = 0;
  EXPECT_NE(read(WritePly("zero_q.ply", Header(1), zero_q)).find("quaternion"), std::string::npos);
  std::string wrong_type = Header(1);
  wrong_type.replace(wrong_type.find("property float opacity"), 22, "property uchar opacity");
  EXPECT_NE(read(WritePly("type.ply", wrong_type, GoodVertex())).find("integer type"), std::string::npos);
  std::string unknown_type = Header(1);
  unknown_type.replace(unknown_type.find("property float x"), 16, "property quad x");
  EXPECT_NE(read(WritePly("unknown.ply", unknown_type, GoodVertex())).find("unknown PLY property type"), std::string::npos);
  std::string missing = Header(1);
  missing.erase(missing.find("property float rot_3\n"), 21);
  EXPECT_NE(read(WritePly("missing.ply", missing, GoodVertex())).find("'rot_3' is missing"), std::string::npos);
  EXPECT_NE(read(WritePly("not.ply", "solid cube\nfacet normal 0 0 1\n", {})).find("not a PLY"), std::string::npos);
  std::string no_end = Header(1);
  no_end.erase(no_end.find("end_header"));
  EXPECT_NE(read(WritePly("no_end.ply", no_end, {})).find("end_header"), std::string::npos);
  EXPECT_NE(read("/nonexistent/x.ply").find("cannot open"), std::string::npos);
}

TEST(Import, AsciiPlyReadsLikeBinary) {
  std::string header = Header(2);
  header.replace(header.find("binary_little_endian"), 20, "ascii");
  const fs::path path = testing::TempDir("import_ascii") / "a.ply";
  {
    std::ofstream out(path);
    out << header << "0 0 0 0.5 0.5 0.5 2 -4 -4 -4 1 0 0 0\n0.1 0.2 0.3 0 0 0 0 -3 -3 -3 0 0 0 1\n";
  }
  PlyReport report;
  const GaussianCloud g = ReadGaussianPly(path, PlyAxes::kInria, &report);
  EXPECT_EQ(report.format, "ascii");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_FLOAT_EQ(g.positions[1].z(), 0.3f);
  EXPECT_NEAR(g.opacities[0], 1 / (1 + std::exp(-2.f)), 1e-6);
  EXPECT_NEAR(g.scales[1].x(), std::exp(-3.f), 1e-7);
  EXPECT_NEAR(std::abs(g.rotations[1].z()), 1.f, 1e-6);
  {
    std::string one = header;
    one.replace(one.find("element vertex 2"), 16, "element vertex 1");
    std::ofstream out(path);
    out << one << "0 0 0 0.5 0.5 0.5 2 -4 -4 -4 1 0 0 zero\n";
  }
  EXPECT_NE(ErrorOf([&] { ReadGaussianPly(path, PlyAxes::kInria); }).find("'zero' is not a number"), std::string::npos);
  // An ASCII header claiming 50 million vertices in a few bytes is refused before allocating.
  {
    std::string huge = header;
    huge.replace(huge.find("element vertex 2"), 16, "element vertex 50000000");
    std::ofstream out(path);
    out << huge << "0 0 0 0.5 0.5 0.5 2 -4 -4 -4 1 0 0 0\n";
  }
  EXPECT_NE(ErrorOf([&] { ReadGaussianPly(path, PlyAxes::kInria); }).find("claims 50000000 vertices"), std::string::npos);
}

TEST(Import, BadMeshesAreRefusedWithTheirReason) {
  const fs::path dir = testing::TempDir("import_bad_mesh");
  const auto read = [](const fs::path& p) { return ErrorOf([&] { ReadMeshAsset(p); }); };
  std::ofstream(dir / "range.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  std::string e = read(dir / "range.obj");
  EXPECT_NE(e.find("range.obj"), std::string::npos) << e;
  EXPECT_NE(e.find("out of"), std::string::npos) << e;
  std::ofstream(dir / "no_faces.obj") << "v 0 0 0\nv 1 0 0\n";
  EXPECT_NE(read(dir / "no_faces.obj").find("no triangles"), std::string::npos);
  std::ofstream(dir / "garbage.glb") << "glTF but not really";
  e = read(dir / "garbage.glb");
  EXPECT_NE(e.find("garbage.glb: cannot read glTF"), std::string::npos) << e;
  std::ofstream(dir / "short.gltf")
      << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],)"
      << R"("bufferViews":[{"buffer":0,"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
      << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
  e = read(dir / "short.gltf");
  EXPECT_NE(e.find("short.gltf"), std::string::npos) << e;
  EXPECT_NE(e.find("past its buffer"), std::string::npos) << e;
  // Files a stranger's asset names are read only when they are regular files (no /dev/zero,
  // no FIFO): the OBJ's material library is skipped with a warning, the glTF's buffer refused.
  std::ofstream(dir / "zero_mtl.obj") << "mtllib ../../../../../../../../dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(ReadMeshAsset(dir / "zero_mtl.obj").mesh.faces.size(), 1u);
  std::ofstream(dir / "zero.gltf")
      << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"/dev/zero"}],)"
      << R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
      << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
  e = read(dir / "zero.gltf");
  EXPECT_NE(e.find("zero.gltf: cannot read glTF"), std::string::npos) << e;
  EXPECT_NE(read(dir / "model.stl").find("no such file"), std::string::npos);
  std::ofstream(dir / "model.stl") << "solid x\n";
  EXPECT_NE(read(dir / "model.stl").find("expects .obj, .gltf or .glb"), std::string::npos);
}

// A one-triangle skinned glTF written beside its buffer: vertex 0 bound to `joint0`, the other
// two to joint 0 with `weight12`. The skinned node's own translation (0, 0, 5) must be ignored;
// joint 0's node is at (1, 0, 0) and its inverse bind matrix translates by (0, 2, 0).
fs::path WriteSkinnedTriangle(const fs::path& dir, const std::string& name, uint8_t joint0, float weight12) {
  std::vector<unsigned char> bin;
  const auto put = [&](const void* p, size_t n) { bin.insert(bin.end(), (const unsigned char*)p, (const unsigned char*)p + n); };
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  put(positions, sizeof positions);
  const uint8_t joints[12] = {joint0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  put(joints, sizeof joints);
  const float weights[12] = {1, 0, 0, 0, weight12, 0, 0, 0, weight12, 0, 0, 0};
  put(weights, sizeof weights);
  const float inverse_bind[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 2, 0, 1};  // column-major
  put(inverse_bind, sizeof inverse_bind);
  std::ofstream(dir / (name + ".bin"), std::ios::binary).write((const char*)bin.data(), std::streamsize(bin.size()));
  std::ofstream(dir / (name + ".gltf"))
      << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":160,"uri":")" << name << R"(.bin"}],)"
      << R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12},)"
      << R"({"buffer":0,"byteOffset":48,"byteLength":48},{"buffer":0,"byteOffset":96,"byteLength":64}],)"
      << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
      << R"({"bufferView":1,"componentType":5121,"count":3,"type":"VEC4"},{"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"},)"
      << R"({"bufferView":3,"componentType":5126,"count":1,"type":"MAT4"}],)"
      << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":1,"WEIGHTS_0":2}}]}],)"
      << R"("skins":[{"joints":[1],"inverseBindMatrices":3}],)"
      << R"("nodes":[{"mesh":0,"skin":0,"translation":[0,0,5]},{"translation":[1,0,0]}],"scenes":[{"nodes":[0,1]}]})";
  return dir / (name + ".gltf");
}

// glTF 2.0 §3.7.3: a skinned vertex goes where its joints' world matrices times their inverse
// bind matrices put it, the skinned node's own transform ignored; a vertex with no weight keeps
// the node's matrix.
TEST(Import, SkinnedGltfVerticesFollowTheirJoints) {
  const fs::path dir = testing::TempDir("import_skin");
  const Asset3D posed = ReadMeshAsset(WriteSkinnedTriangle(dir, "posed", 0, 1));
  ASSERT_EQ(posed.mesh.positions.size(), 3u);
  EXPECT_TRUE(posed.mesh.positions[0].isApprox(Eigen::Vector3f(1, 2, 0))) << posed.mesh.positions[0].transpose();
  EXPECT_TRUE(posed.mesh.positions[1].isApprox(Eigen::Vector3f(2, 2, 0))) << posed.mesh.positions[1].transpose();
  EXPECT_TRUE(posed.mesh.positions[2].isApprox(Eigen::Vector3f(1, 3, 0))) << posed.mesh.positions[2].transpose();
  const Asset3D unweighted = ReadMeshAsset(WriteSkinnedTriangle(dir, "unweighted", 0, 0));
  EXPECT_TRUE(unweighted.mesh.positions[1].isApprox(Eigen::Vector3f(1, 0, 5))) << unweighted.mesh.positions[1].transpose();
  const std::string e = ErrorOf([&] { ReadMeshAsset(WriteSkinnedTriangle(dir, "bad_joint", 3, 1)); });
  EXPECT_NE(e.find("bad_joint.gltf"), std::string::npos) << e;
  EXPECT_NE(e.find("names joint 3, out of range (1 joints)"), std::string::npos) << e;
}

TEST(Import, BadViewsFoldersAreRefusedWithTheirReason) {
  const fs::path dir = testing::TempDir("import_bad_views");
  const auto read = [](const fs::path& p) { return ErrorOf([&] { ReadViewsFolder(p); }); };
  EXPECT_NE(read(dir).find("needs cameras.json"), std::string::npos);
  std::ofstream(dir / "cameras.json") << "{\"views\": [";
  EXPECT_NE(read(dir).find("not valid JSON"), std::string::npos);
  cv::imwrite((dir / "a.png").string(), cv::Mat(8, 8, CV_8UC4, cv::Scalar(0, 0, 255, 255)));
  std::ofstream(dir / "cameras.json") << R"({"views": [{"file": "a.png", "yaw": 90, "pitch": 0}]})";
  EXPECT_NE(read(dir).find("no view at yaw 0, pitch 0"), std::string::npos);
  std::ofstream(dir / "cameras.json") << R"({"views": [{"file": "missing.png", "yaw": 0, "pitch": 0}]})";
  EXPECT_NE(read(dir).find("missing.png: cannot read"), std::string::npos);
  cv::imwrite((dir / "rgb.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 255)));
  std::ofstream(dir / "cameras.json") << R"({"views": [{"file": "rgb.png", "yaw": 0, "pitch": 0}]})";
  EXPECT_NE(read(dir).find("alpha channel"), std::string::npos);
  std::ofstream(dir / "cameras.json") << R"({"views": [{"file": "a.png", "yaw": 0, "pitch": 120}]})";
  EXPECT_NE(read(dir).find("pitch must be"), std::string::npos);
  std::ofstream(dir / "cameras.json") << R"({"views": [{"file": "a.png", "yaw": 0, "pitch": 0, "depth": "a.png"}]})";
  EXPECT_NE(read(dir).find("depth_range_px"), std::string::npos);
}

TEST(Import, LifterSpecsParseAndRefuseNonsense) {
  EXPECT_EQ(ParseLifter("inflate").kind, LifterKind::kInflate);
  EXPECT_EQ(ParseLifter("ply:a/b.ply").path, "a/b.ply");
  EXPECT_EQ(ParseLifter("views:dir").kind, LifterKind::kViews);
  EXPECT_EQ(ToString(ParseLifter("mesh:x.glb")), "mesh:x.glb");
  EXPECT_THROW(ParseLifter("ply:"), InputError);
  EXPECT_THROW(ParseLifter("trellis:x"), InputError);
  EXPECT_THROW(ParseLifter("x.ply"), InputError);
}

}  // namespace
}  // namespace svg360
