#include "svg360/lift/inflate/inflate.h"

#include <gtest/gtest.h>

#include "svg360/util/testing.h"

namespace svg360 {
namespace {

Drawing FromText(const std::string& text, int size = 256) {
  InputOptions options;
  options.size = size;
  return BuildDrawing(ParseSvg(text, "test.svg", options.load), options);
}

TEST(Inflate, DiskBecomesAHemisphereWithinTwoPercent) {
  // Radius 40 of a 100-unit canvas: R = 0.4 object units.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <circle cx="50" cy="50" r="40" fill="#3366cc"/></svg>)SVG",
                             512);
  InflateOptions options;
  options.shape = ShapePrior::kInflate;  // auto would revolve a disk (into a sphere)
  options.depth = 1.0;
  options.max_half_thickness = 1.0;  // the cap must not bend the profile here...
  const Asset3D asset = InflateDrawing(d, options);
  const double R = 0.4;
  double worst = 0;
  int checked = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions) {
    const double r = std::hypot(p.x(), p.y());
    if (r > 0.95 * R) continue;  // ...and the rim is where the grid, not the solver, decides
    const double expected = std::sqrt(R * R - r * r);
    // The soft cap at 1.0 * drawing size changes z by tanh's curvature only: undo it exactly.
    const double cap = 1.0 * 0.8;
    const double z = cap * std::atanh(std::min(0.999999, std::abs(double(p.z())) / cap));
    worst = std::max(worst, std::abs(z - expected) / R);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(worst, 0.02);
}

TEST(Inflate, MeshIsClosedAndWatertight) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M10 50 C10 10 90 10 90 50 C90 90 60 60 50 90 C40 60 10 90 10 50z" fill="#c33"/>
      <rect x="40" y="5" width="20" height="50" fill="#3c3"/>
      <circle cx="30" cy="45" r="5" fill="#000"/></svg>)SVG");
  const Asset3D asset = InflateDrawing(d, InflateOptions{});
  EXPECT_GT(asset.mesh.faces.size(), 1000u);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  for (const auto& path : testing::SharedSvgs("dev")) {
    if (path.filename().string().find("dolphin") == std::string::npos &&
        path.filename().string().find("motor-scooter") == std::string::npos)
      continue;
    InputOptions input;
    input.size = 256;
    const Asset3D a = InflateDrawing(LoadDrawing(path, input), InflateOptions{});
    EXPECT_EQ(a.mesh.CountNonManifoldEdges(), 0) << path;
  }
}

TEST(Inflate, DecalsArePartsInsideAnEarlierPart) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="10" width="60" height="60" fill="#c33"/>
      <circle cx="30" cy="30" r="5" fill="#000"/>
      <circle cx="30" cy="30" r="2" fill="#fff"/>
      <rect x="60" y="60" width="30" height="30" fill="#33c"/></svg>)SVG");
  const std::vector<int> root = ClassifyDecals(d, 0.95);
  ASSERT_EQ(root.size(), 4u);
  EXPECT_EQ(root[0], 0);  // body
  EXPECT_EQ(root[1], 1);  // eye on the square
  EXPECT_EQ(root[2], 1);  // pupil -> eye -> square: chains resolve to the root body
  EXPECT_EQ(root[3], 0);  // sticks out: a body of its own
}

TEST(Inflate, LaterBodiesAreInFrontWhereTheyOverlap) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="10" width="50" height="50" fill="#c33"/>
      <rect x="40" y="40" width="50" height="50" fill="#33c"/></svg>)SVG");
  const Asset3D asset = InflateDrawing(d, InflateOptions{});
  // Highest front z of each body over the overlap square (45..55 units -> object coordinates).
  float top[2] = {-1, -1};
  for (size_t f = 0; f < asset.mesh.faces.size(); ++f) {
    if (asset.mesh.face_back[f]) continue;
    const Eigen::Vector3f p = asset.mesh.positions[asset.mesh.faces[f][0]];
    const Eigen::Vector2f uv = asset.mesh.uvs[asset.mesh.faces[f][0]];
    if (uv.x() > 45 * 2.56 && uv.x() < 55 * 2.56 && uv.y() > 45 * 2.56 && uv.y() < 55 * 2.56) {
      top[asset.mesh.face_body[f]] = std::max(top[asset.mesh.face_body[f]], p.z());
    }
  }
  EXPECT_GT(top[1], top[0]);
}

}  // namespace
}  // namespace svg360
