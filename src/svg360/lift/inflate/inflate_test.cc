#include "svg360/lift/inflate/inflate.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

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
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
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

// The user's per-part controls (issue 38 §1): --part-depth thickens that body alone (in both
// depth models), --depth-scale the whole object, --part-flat paints a body on the part under it.
TEST(Inflate, PartDepthFlatAndDepthScaleDoWhatTheySay) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="5" y="30" width="50" height="40" fill="#c33"/>
      <circle cx="70" cy="50" r="22" fill="#3c3"/></svg>)SVG");
  const auto depth_of = [](const Asset3D& a, int body) {  // the body's extent in z
    float lo = 1e9f, hi = -1e9f;
    for (size_t f = 0; f < a.mesh.faces.size(); ++f)
      if (a.mesh.face_body[f] == body)
        for (int k = 0; k < 3; ++k) {
          lo = std::min(lo, a.mesh.positions[a.mesh.faces[f][k]].z());
          hi = std::max(hi, a.mesh.positions[a.mesh.faces[f][k]].z());
        }
    return hi - lo;
  };
  const auto body_of = [](const Asset3D& a, int label) {
    for (size_t b = 0; b < a.bodies.size(); ++b)
      if (a.bodies[b].part_label == label) return int(b);
    return -1;
  };
  for (const DepthModel model : {DepthModel::kObject, DepthModel::kParts}) {
    InflateOptions plain;
    plain.depth_model = model;
    LiftReport before, after;
    const Asset3D a = InflateDrawing(d, plain, &before);
    InflateOptions thick = plain;
    thick.part_depths = {{"p002", 2.0}};
    const Asset3D b = InflateDrawing(d, thick, &after);
    EXPECT_NEAR(after.parts[1].max_half_thickness, 2 * before.parts[1].max_half_thickness, 1e-4) << ToString(model);
    EXPECT_NEAR(after.parts[0].max_half_thickness, before.parts[0].max_half_thickness, 1e-4) << ToString(model);
    // (depth model parts: the mid-surface moves with the thickness, so the extent grows less)
    EXPECT_GT(depth_of(b, body_of(b, 2)), 1.5f * depth_of(a, body_of(a, 2))) << ToString(model);
    EXPECT_EQ(b.mesh.CountNonManifoldEdges(), 0) << ToString(model);

    InflateOptions shallow = plain;
    shallow.depth_scale = 0.5;
    const Asset3D c = InflateDrawing(d, shallow);
    ASSERT_EQ(c.mesh.positions.size(), a.mesh.positions.size());
    for (size_t v = 0; v < a.mesh.positions.size(); v += 97) {
      EXPECT_FLOAT_EQ(c.mesh.positions[v].z(), 0.5f * a.mesh.positions[v].z());
      EXPECT_FLOAT_EQ(c.mesh.positions[v].x(), a.mesh.positions[v].x());
    }
  }
  InflateOptions flat;
  flat.flat_parts = {"p002"};
  LiftReport rep;
  const Asset3D f = InflateDrawing(d, flat, &rep);
  EXPECT_EQ(rep.parts[1].role, "decal");
  EXPECT_EQ(rep.parts[1].parent, 1);
  EXPECT_TRUE(rep.parts[1].flat);
  EXPECT_EQ(f.bodies.size(), 1u);
  InflateOptions bad;
  bad.flat_parts = {"p001"};  // nothing is painted before the first part
  EXPECT_THROW(InflateDrawing(d, bad), InputError);
  bad.flat_parts = {"nope"};
  EXPECT_THROW(InflateDrawing(d, bad), InputError);
  InflateOptions on_a_decal = flat;
  on_a_decal.part_depths = {{"p002", 2.0}};  // a sticker has no depth of its own
  EXPECT_THROW(InflateDrawing(d, on_a_decal), InputError);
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

// Issue 40 §3: a veil at opacity 0.4 over a decal on a body. Its texels show the veil wherever it
// is drawn (by coverage, not opacity), and the under-labels what lies beneath it; a body with no
// see-through decal has none.
TEST(Inflate, SeeThroughDecalsShowWhereDrawnAndKeepWhatLiesUnderThem) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="10" width="80" height="80" fill="#36c"/>
      <circle cx="50" cy="40" r="15" fill="#fc9"/>
      <rect x="10" y="50" width="80" height="40" fill="#fff" opacity="0.4"/>
      <rect x="0" y="0" width="8" height="8" fill="#000"/></svg>)SVG");
  const Asset3D asset = InflateDrawing(d, InflateOptions{});
  const auto body = std::find_if(asset.bodies.begin(), asset.bodies.end(), [](const BodyTexture& b) { return b.part_label == 1; });
  ASSERT_NE(body, asset.bodies.end());
  ASSERT_FALSE(body->front_under_labels.empty());
  // Texel coordinates: input raster pixels (256 px for 100 units) less the texture's origin.
  const auto at = [&](const cv::Mat& labels, double ux, double uy) {
    return labels.at<uint16_t>(int(uy * 2.56) - body->roi.y, int(ux * 2.56) - body->roi.x);
  };
  EXPECT_EQ(at(body->front_labels, 50, 52), 3);        // the veil over the face
  EXPECT_EQ(at(body->front_under_labels, 50, 52), 2);  // the face under it
  EXPECT_EQ(at(body->front_labels, 20, 80), 3);        // the veil over the body
  EXPECT_EQ(at(body->front_under_labels, 20, 80), 1);  // the body under it
  EXPECT_EQ(at(body->front_under_labels, 50, 40), 2);  // elsewhere the same as front_labels
  for (const BodyTexture& other : asset.bodies) {
    if (other.part_label != 1) {
      EXPECT_TRUE(other.front_under_labels.empty());
    }
  }
  EXPECT_TRUE(HasSeeThroughParts(asset));
}

TEST(Inflate, AGlowIsABodyOfItsOwnInFrontAndTheObjectStaysWholeUnderIt) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <defs><radialGradient id="g"><stop offset="0" stop-color="#fff7c0" stop-opacity="0.9"/>
        <stop offset="1" stop-color="#fff7c0" stop-opacity="0"/></radialGradient></defs>
      <rect x="20" y="45" width="60" height="45" fill="#e86a5a"/>
      <circle cx="50" cy="35" r="30" fill="url(#g)"/></svg>)SVG");
  ASSERT_TRUE(d.parts[1].fades);
  for (DepthModel model : {DepthModel::kObject, DepthModel::kParts}) {
    InflateOptions options;
    options.depth_model = model;
    const Asset3D asset = InflateDrawing(d, options);
    ASSERT_EQ(asset.bodies.size(), 2u);
    EXPECT_TRUE(HasSeeThroughParts(asset));
    // Texel (uv) extents of each body's front faces, in input raster pixels (2.56 a unit).
    float glow_reach = 0, body_top = 1e9f, body_front = -1, glow_front = -1;
    for (size_t f = 0; f < asset.mesh.faces.size(); ++f) {
      if (asset.mesh.face_back[f]) continue;
      const BodyTexture& body = asset.bodies[asset.mesh.face_body[f]];
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2f uv = asset.mesh.uvs[asset.mesh.faces[f][k]] / 2.56f;
        const float z = asset.mesh.positions[asset.mesh.faces[f][k]].z();
        const bool over_body = uv.x() > 40 && uv.x() < 60 && uv.y() > 50 && uv.y() < 60;
        if (body.part_label == 2) {
          EXPECT_TRUE(body.fades);
          glow_reach = std::max(glow_reach, std::hypot(uv.x() - 50.f, uv.y() - 35.f));
          if (over_body) glow_front = std::max(glow_front, z);
        } else {
          body_top = std::min(body_top, uv.y());
          if (over_body) body_front = std::max(body_front, z);
        }
      }
    }
    EXPECT_GT(glow_reach, 28) << "the glow is all of its circle, not the disk where it is half opaque";
    EXPECT_LT(body_top, 46) << "the body's surface is whole under the glow";
    EXPECT_GT(glow_front, body_front) << "the glow lies in front of the body";
  }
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

// Highest |z| among the mesh vertices whose (x, y) lies in the box [x0, x1] x [y0, y1] (object units).
double MaxDepthIn(const Asset3D& asset, double x0, double x1, double y0, double y1) {
  double best = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions)
    if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) best = std::max(best, std::abs(double(p.z())));
  return best;
}

TEST(Inflate, RoundMakesATubeAsDeepAsItIsWideWherePoissonMakesItDeeper) {
  // A 60 x 16 bar of a 100-unit canvas: half width 0.08 object units.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="20" y="42" width="60" height="16" fill="#963"/></svg>)SVG",
                             512);
  InflateOptions options;
  options.shape = ShapePrior::kRound;
  const double round_half = MaxDepthIn(InflateDrawing(d, options), -0.1, 0.1, -0.1, 0.1);
  EXPECT_NEAR(round_half, 0.08, 0.08 * 0.05);
  options.shape = ShapePrior::kInflate;
  options.max_half_thickness = 1.0;  // no cap: the solver's own depth
  const double poisson_half = MaxDepthIn(InflateDrawing(d, options), -0.1, 0.1, -0.1, 0.1);
  EXPECT_NEAR(poisson_half / round_half, std::sqrt(2.0), 0.1);
}

TEST(Inflate, ObjectSurfaceRunsOnAcrossPartsAndStaysWatertight) {
  // Two parts side by side, as a traced illustration partitions an object: one surface, no
  // groove where they meet, closed.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M10 30 H50 V70 H10 Z" fill="#c33"/><path d="M50 30 H80 C95 30 95 70 80 70 H50 Z" fill="#36c"/></svg>)SVG",
                             256);
  InflateOptions options;
  options.shape = ShapePrior::kInflate;
  const Asset3D asset = InflateDrawing(d, options);
  ASSERT_EQ(asset.bodies.size(), 2u);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  // At the shared border (x = 50 units; the bounding box spans 10 to 91.25) the front is as high
  // as just beside it.
  const double centre_x = (50 - 50.625) / 100.0;
  const double at_border = MaxDepthIn(asset, centre_x - 0.005, centre_x + 0.005, -0.05, 0.05);
  const double beside = MaxDepthIn(asset, centre_x - 0.05, centre_x - 0.03, -0.05, 0.05);
  EXPECT_GT(at_border, 0.9 * beside);
  // The parts model pinches each part to its mid-plane at its own outline: a groove.
  options.depth_model = DepthModel::kParts;
  const Asset3D parts = InflateDrawing(d, options);
  EXPECT_LT(MaxDepthIn(parts, centre_x - 0.005, centre_x + 0.005, -0.05, 0.05),
            0.6 * MaxDepthIn(parts, centre_x - 0.05, centre_x - 0.03, -0.05, 0.05));
}

TEST(Inflate, ObjectSurfaceShowsTheTopLayerInFrontAndTheFirstLayerBehind) {
  // A patch painted over a body that it sticks out of (so not a decal): seen from the front the
  // patch, seen from behind the body painted first, as a drawing seen from behind.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <circle cx="45" cy="50" r="35" fill="#c33"/><rect x="50" y="40" width="45" height="20" fill="#36c"/></svg>)SVG",
                             256);
  InflateOptions options;
  options.shape = ShapePrior::kInflate;
  const Asset3D asset = InflateDrawing(d, options);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  int front_patch = 0, back_patch = 0, front_checked = 0, back_checked = 0;
  for (size_t f = 0; f < asset.mesh.faces.size(); ++f) {
    const Eigen::Vector2f uv = asset.mesh.uvs[asset.mesh.faces[f][0]];
    // Where both overlap, away from their outlines: x 55..75, y 45..55 units (2.56 px each).
    if (uv.x() < 55 * 2.56 || uv.x() > 75 * 2.56 || uv.y() < 45 * 2.56 || uv.y() > 55 * 2.56) continue;
    const bool patch = asset.bodies[asset.mesh.face_body[f]].part_label == 2;
    if (asset.mesh.face_back[f]) {
      ++back_checked;
      back_patch += patch;
    } else {
      ++front_checked;
      front_patch += patch;
    }
  }
  EXPECT_GT(front_checked, 20);  // faces there (flat cells merge into larger ones)
  EXPECT_EQ(front_patch, front_checked);
  EXPECT_GT(back_checked, 20);
  EXPECT_EQ(back_patch, 0);
}

TEST(Inflate, FrontalBoxIsAsDeepAsTheBoxDepth) {
  // A mirror-symmetric, straight-edged drawing (a cabinet front, 60 x 40 of 100 units): auto
  // makes a box box_depth x width^(1-e) x height^e deep, e = box_depth_height_weight (0.3).
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="20" y="30" width="60" height="40" fill="#a73"/>
      <rect x="30" y="40" width="40" height="8" fill="#530"/></svg>)SVG",
                             256);
  for (const double e : {0.3, 0.0, 1.0}) {
    InflateOptions options;
    options.box_depth_height_weight = e;
    LiftReport report;
    const Asset3D asset = InflateDrawing(d, options, &report);
    EXPECT_EQ(report.shape, ShapePrior::kExtrude) << report.shape_reason;
    // Half the depth, at the front's centre: 0.133 at the default, 0.15 as deep as half the
    // width, 0.10 as half the height.
    EXPECT_NEAR(MaxDepthIn(asset, -0.1, 0.1, -0.1, 0.1), 0.5 * 0.5 * std::pow(0.6, 1 - e) * std::pow(0.4, e), 0.005)
        << "e = " << e;
  }
}

TEST(Inflate, ASparseFrontalBoxIsRevolvedRunByRun) {
  // A stool from the front (a seat 60 x 8 on two legs 6 x 40 at its ends): straight-edged and
  // mirror symmetric, but filling a third of its box. Revolved run by run, the seat is as deep
  // as it is wide and each leg as deep as it is wide, where one box would give the legs the
  // seat's depth.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="20" y="26" width="60" height="8" fill="#a0522d"/>
      <rect x="20" y="34" width="6" height="40" fill="#6d4c41"/>
      <rect x="74" y="34" width="6" height="40" fill="#6d4c41"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  EXPECT_EQ(report.shape, ShapePrior::kRevolve) << report.shape_reason;
  EXPECT_LT(report.cues.box_fill, kSparseBoxFill);
  // The seat's centre (object units: 100 drawing units = 1; y up): half its width deep.
  EXPECT_NEAR(MaxDepthIn(asset, -0.05, 0.05, 0.12, 0.2), 0.30, 0.02);
  // A leg's middle: half the leg's width deep, not the seat's.
  EXPECT_NEAR(MaxDepthIn(asset, -0.29, -0.25, -0.15, -0.05), 0.03, 0.01);
}

TEST(Inflate, LongCompactProfileIsABoxAsDeepAsItsHeightTimesTheProfileDepth) {
  // A tank side-on: hull, turret and a gun to the left; long (aspect 3), compact, asymmetric.
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="10" y="50" width="80" height="20" fill="#6b6b3a"/>
      <rect x="35" y="40" width="25" height="11" fill="#7a7a45"/>
      <rect x="0" y="43" width="36" height="3" fill="#555"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  EXPECT_EQ(report.shape, ShapePrior::kExtrude) << report.shape_reason;
  EXPECT_NE(report.shape_reason.find("vehicle"), std::string::npos) << report.shape_reason;
  // Half of 1.5 x the silhouette's height (30 of 100 units) at the hull's centre.
  EXPECT_NEAR(MaxDepthIn(asset, -0.05, 0.05, -0.12, -0.05), 0.5 * 1.5 * 0.3, 0.01);
}

// How the mesh's vertices below drawing row `row` (of a 100-unit viewBox whose bounding box is
// centred at `centre_y`) lie about the mid-plane z = 0: the nearest and farthest |z|, and how
// many are in front of it and behind it.
struct MidPlaneSpread {
  double nearest = 1, farthest = 0;
  int positive = 0, negative = 0;
};
MidPlaneSpread SpreadBelow(const Asset3D& asset, double centre_y, double row) {
  MidPlaneSpread s;
  for (const Eigen::Vector3f& p : asset.mesh.positions) {
    if (p.y() > (centre_y - row) / 100.0) continue;
    s.nearest = std::min(s.nearest, double(std::abs(p.z())));
    s.farthest = std::max(s.farthest, double(std::abs(p.z())));
    if (p.z() > 1e-6f) ++s.positive;
    if (p.z() < -1e-6f) ++s.negative;
  }
  return s;
}

// An animal in profile: a body, a head to the right, two legs drawn below the body; `extra`
// goes after them.
Drawing AnimalInProfile(const std::string& extra = "") {
  return FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M15 35 H70 V25 H88 V45 H70 V60 H15 Z" fill="#963"/>
      <rect x="20" y="59" width="6" height="30" fill="#963"/>
      <rect x="58" y="59" width="6" height="30" fill="#963"/>)SVG" +
                      extra + "</svg>",
                  256);
}

TEST(Inflate, ProfileLegsGetAFarSideTwin) {
  const Drawing d = AnimalInProfile();
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  EXPECT_EQ(report.far_side_twins, 2);
  // Below the body (y < -0.15 object units from the bbox centre) every vertex is off the
  // mid-plane: two legs at +-offset, none in the middle.
  const MidPlaneSpread legs = SpreadBelow(asset, (25 + 89) / 2.0, 75);
  EXPECT_GT(legs.nearest, 0.01);
  EXPECT_GT(legs.positive, 50);
  EXPECT_EQ(legs.positive, legs.negative);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  InflateOptions off;
  off.far_side_twins = false;
  LiftReport none;
  InflateDrawing(d, off, &none);
  EXPECT_EQ(none.far_side_twins, 0);
}

// An upward limb (an ear, an antler, a guitar's neck) stays on the mid-plane: twinned, it made a
// guitar two necks seen from the side and lost on the corpus and gt3d (docs/corpus.md). The
// animal above with a tall ear on its head: the two legs are twinned, the ear is not.
TEST(Inflate, AnUpwardLimbIsNotTwinned) {
  const Drawing d = AnimalInProfile(R"SVG(<rect x="80" y="5" width="5" height="21" fill="#963"/>)SVG");
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  EXPECT_EQ(report.far_side_twins, 2);
  // Above the head (drawing y < 22; the bbox centre is at y = 47) the ear is one piece about the
  // mid-plane, no deeper than it is wide (2.5 units = 0.025 object units, and a margin).
  double ear_depth = 0;
  int ear_vertices = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions)
    if (p.y() > (47 - 22) / 100.0) ear_depth = std::max(ear_depth, double(std::abs(p.z()))), ++ear_vertices;
  EXPECT_GT(ear_vertices, 10);
  EXPECT_LT(ear_depth, 0.04);
}

// A single limb standing on the ground is a trunk or a stem, on the mid-plane: a tree in profile
// (a crown leaning right, one trunk down to the ground) gets no twin, unlike the animal above.
TEST(Inflate, ASingleStandingLimbIsNotTwinned) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M40 45 L44 45 L47 92 L41 92 Z" fill="#6d4c41"/>
      <ellipse cx="50" cy="30" rx="30" ry="18" fill="#2e7d32"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  ASSERT_TRUE(IsProfile(report.cues)) << report.cues.ToJson().dump();  // where twins are made
  EXPECT_EQ(report.far_side_twins, 0);
  // Below the crown (y < -0.08 object units from the bbox centre, 12..92 in the drawing) the
  // trunk is one post on the mid-plane: its seam at z = 0, as deep on both sides, and no deeper
  // than it is wide (a twin would sit off the mid-plane, as the legs above do).
  const MidPlaneSpread trunk = SpreadBelow(asset, (12 + 92) / 2.0, 60);
  EXPECT_LT(trunk.nearest, 0.002);
  EXPECT_LT(trunk.farthest, 0.05);
  EXPECT_GT(trunk.positive, 20);
  EXPECT_EQ(trunk.positive, trunk.negative);
}

// A tree in profile whose crown leans off its one trunk (issue 16): the crown is revolved, so
// seen from the side it is about as wide as from the front, instead of the thin relief the
// profile's inflation gave.
TEST(Inflate, ATreeOnOneTrunkIsRevolved) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M31 40 L35 40 L35 92 L31 92 Z" fill="#6d4c41"/>
      <ellipse cx="50" cy="30" rx="28" ry="16" fill="#2e7d32"/>
      <circle cx="72" cy="22" r="12" fill="#388e3c"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  ASSERT_LT(report.cues.mirror_symmetry, kFrontalSymmetry) << report.cues.ToJson().dump();
  EXPECT_EQ(report.shape, ShapePrior::kRevolve) << report.shape_reason;
  EXPECT_NE(report.shape_reason.find("stalk"), std::string::npos) << report.shape_reason;
  EXPECT_EQ(report.far_side_twins, 0);
  EXPECT_EQ(asset.mesh.CountNonManifoldEdges(), 0);
  // The crown row through the ellipse's centre (y = 30) is a circle: half of its ~56-unit run.
  const double centre_x = (22 + 84) / 2.0, centre_y = (10 + 92) / 2.0;
  const double y = (centre_y - 30) / 100.0;
  EXPECT_GT(MaxDepthIn(asset, (40 - centre_x) / 100.0, (60 - centre_x) / 100.0, y - 0.01, y + 0.01), 0.8 * 0.28);
  // With a prior given on the command line the stalk rule stays out of the way.
  InflateOptions inflate;
  inflate.shape = ShapePrior::kInflate;
  LiftReport given;
  InflateDrawing(d, inflate, &given);
  EXPECT_EQ(given.shape, ShapePrior::kInflate);
}

// A long animal in profile whose fin reaches the bottom of its box (a whale, corpus fish_pack):
// the fin stands under the rest as a tree's trunk does, but revolving a body three times as long
// as tall about it would make a disc as deep as the whale is long. It stays round, no deeper than
// it is tall.
TEST(Inflate, ALongProfileOnAFinIsNotRevolvedAboutIt) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M6 42 C10 30 30 28 50 32 L80 38 L94 32 L90 42 L94 50 L80 44 L50 50 C30 54 10 52 6 42 Z"
            fill="#5c6b9c"/>
      <path d="M34 48 L40 48 L44 64 L39 64 Z" fill="#5c6b9c"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  ASSERT_LT(report.cues.mirror_symmetry, kFrontalSymmetry) << report.cues.ToJson().dump();
  ASSERT_GT(report.cues.aspect, kMaxStalkAspect);
  EXPECT_EQ(report.shape, ShapePrior::kRound) << report.shape_reason;
  EXPECT_EQ(report.shape_reason.find("stalk"), std::string::npos) << report.shape_reason;
  double deepest = 0;
  for (const Eigen::Vector3f& p : asset.mesh.positions) deepest = std::max(deepest, double(std::abs(p.z())));
  EXPECT_LT(deepest, 0.12);  // the body is 20 units tall (0.2 object units): half of it and a margin
}

// A round profile (a disc-shaped fish) is scaled in depth so that its side view covers at most
// max_side_area of the drawing's area (0.4 here); without the cap its round cross sections make
// it a ball.
TEST(Inflate, RoundProfileSideViewIsCappedInArea) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <ellipse cx="45" cy="50" rx="32" ry="30" fill="#7a6e4e"/>
      <path d="M74 50 L94 34 L94 66 Z" fill="#7a6e4e"/>
      <circle cx="30" cy="42" r="5" fill="#111"/></svg>)SVG",
                             256);
  InflateOptions cap;
  cap.max_side_area = 0.4;
  LiftReport capped;
  const Asset3D a = InflateDrawing(d, cap, &capped);
  ASSERT_EQ(capped.shape, ShapePrior::kRound) << capped.shape_reason;
  EXPECT_GT(capped.side_over_front_area, 0.5);  // a ball: about 0.8 before the cap
  EXPECT_NEAR(capped.side_area_scale, 0.4 / capped.side_over_front_area, 1e-6);
  InflateOptions no_cap;
  no_cap.max_side_area = 0;
  LiftReport uncapped;
  const Asset3D b = InflateDrawing(d, no_cap, &uncapped);
  EXPECT_EQ(uncapped.side_area_scale, 1);
  const double deep_capped = MaxDepthIn(a, -0.1, 0.1, -0.1, 0.1), deep = MaxDepthIn(b, -0.1, 0.1, -0.1, 0.1);
  EXPECT_NEAR(deep_capped / deep, capped.side_area_scale, 0.02);
  // The front is the drawing either way: the cap only changes depth.
  double widest_a = 0, widest_b = 0;
  for (const Eigen::Vector3f& p : a.mesh.positions) widest_a = std::max(widest_a, double(std::abs(p.x())));
  for (const Eigen::Vector3f& p : b.mesh.positions) widest_b = std::max(widest_b, double(std::abs(p.x())));
  EXPECT_NEAR(widest_a, widest_b, 1e-6);
}

// By default no object turned a quarter shows more than the drawing shows (a drawing shows its
// object from its largest side): a tall, narrow box front (a plank, a sign post) whose box depth
// (0.5 x sqrt(12 x 80) = 15.5 units with the box depth's geometric mean, e = 0.5) would exceed
// its width is made as deep as it is wide.
TEST(Inflate, NoSideViewCoversMoreThanTheDrawing) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="44" y="10" width="12" height="80" fill="#8a6a3a"/></svg>)SVG",
                             256);
  InflateOptions options;
  options.box_depth_height_weight = 0.5;
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, options, &report);
  ASSERT_EQ(report.shape, ShapePrior::kExtrude) << report.shape_reason;
  EXPECT_NEAR(report.side_over_front_area, 15.5 / 12, 0.05);
  EXPECT_NEAR(report.side_area_scale, 1 / report.side_over_front_area, 1e-6);
  // Half its width deep at its centre, in object units (100 drawing units = 1).
  EXPECT_NEAR(MaxDepthIn(asset, -0.03, 0.03, -0.1, 0.1), 0.06, 0.005);
}

// A straight-edged front that fills its box is a box even when a lean-to on one side breaks its
// mirror symmetry (a house with a shed, a chimney), and it gets a front box's depth, not a
// vehicle's.
TEST(Inflate, BoxFrontWithALeanToIsABox) {
  const Drawing d = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="15" y="25" width="55" height="60" fill="#c8a46e"/>
      <rect x="70" y="50" width="20" height="35" fill="#a0522d"/>
      <rect x="30" y="45" width="14" height="20" fill="#5b3a1a"/></svg>)SVG",
                             256);
  LiftReport report;
  const Asset3D asset = InflateDrawing(d, InflateOptions{}, &report);
  ASSERT_LT(report.cues.mirror_symmetry, kFrontalSymmetry) << report.cues.ToJson().dump();
  EXPECT_TRUE(IsBoxFront(report.cues)) << report.cues.ToJson().dump();
  EXPECT_FALSE(IsProfile(report.cues));
  EXPECT_EQ(report.shape, ShapePrior::kExtrude) << report.shape_reason;
  EXPECT_EQ(report.far_side_twins, 0);
  // 0.5 x sqrt(75 x 60) units deep at the house's centre (x = 42.5, y = 55 in drawing units).
  const double cx = (42.5 - 52.5) / 100.0, cy = (55 - 55) / 100.0;
  EXPECT_NEAR(MaxDepthIn(asset, cx - 0.05, cx + 0.05, cy - 0.05, cy + 0.05), 0.5 * 0.5 * std::sqrt(0.75 * 0.6), 0.01);
}

// The smallest |z| of the front sheet's vertices in a window: 0 where the surface dips to its
// outline there.
double MinFrontDepthIn(const Asset3D& asset, double x0, double x1, double y0, double y1) {
  double least = 1e9;
  for (const Eigen::Vector3f& p : asset.mesh.positions)
    if (p.z() > 0 && p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) least = std::min(least, double(p.z()));
  return least;
}

TEST(Inflate, AHairlineCrackBetweenRegionsIsSealedAndTheBoxStaysWhole) {
  // A wall traced slat by slat: two regions 0.6 units (1.5 px at 256) apart, as a tracer leaves
  // them. Sealed, the box runs across the crack at its full depth; unsealed, it is two slabs
  // whose bevels dip to nothing along the crack.
  const Drawing wall = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="20" y="30" width="60" height="19.7" fill="#a98"/>
      <rect x="20" y="50.3" width="60" height="19.7" fill="#987"/></svg>)SVG",
                                256);
  InflateOptions options;
  options.shape = ShapePrior::kExtrude;
  LiftReport report;
  const Asset3D sealed = InflateDrawing(wall, options, &report);
  const double box_half = MaxDepthIn(sealed, -0.1, 0.1, -0.15, 0.15);
  EXPECT_GT(report.sealed_crack_pixels, 60 * 2.56);  // the crack's length, at least a pixel high
  EXPECT_LT(report.sealed_crack_pixels, 60 * 2.56 * 3);
  EXPECT_GT(MinFrontDepthIn(sealed, -0.1, 0.1, -0.02, 0.02), 0.9 * box_half);
  options.seal_cracks_px = 0;
  const Asset3D cracked = InflateDrawing(wall, options, &report);
  EXPECT_EQ(report.sealed_crack_pixels, 0);
  EXPECT_LT(MinFrontDepthIn(cracked, -0.1, 0.1, -0.02, 0.02), 0.5 * box_half);

  // Gaps wider than the seal's reach and concave corners are the drawing's, not cracks.
  const Drawing apart = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M20 20 H50 V50 H80 V80 H20 Z" fill="#a98"/>
      <rect x="55" y="20" width="25" height="26" fill="#987"/></svg>)SVG",
                                256);
  InflateDrawing(apart, InflateOptions{}, &report);
  EXPECT_EQ(report.sealed_crack_pixels, 0);
}

TEST(Inflate, AThreeQuarterDrawingIsUnfoldedAndTurnedToItsYaw) {
  // A thin plank drawn from yaw 60 (--drawing-yaw 60): the drawing shows it at half its length.
  // Lifted, it is unfolded to about twice the drawn width (a flat object's 1 / cos 60), turned so
  // that it is as wide as the drawing at yaw 0, and as long as that seen square-on from yaw -60.
  const Drawing plank = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect x="30" y="45" width="40" height="10" fill="#a73"/></svg>)SVG",
                                 256);
  InflateOptions options;
  options.shape = ShapePrior::kExtrude;
  options.box_depth = 0.05;
  const Asset3D square = InflateDrawing(plank, options);
  options.drawing_yaw = 60;
  const Asset3D turned = InflateDrawing(plank, options);
  const auto extent_x = [](const Asset3D& a, double turn_degrees) {
    const Eigen::Matrix3f r = Eigen::AngleAxisf(float(turn_degrees * M_PI / 180), Eigen::Vector3f::UnitY()).toRotationMatrix();
    float lo = 1e9f, hi = -1e9f;
    for (const Eigen::Vector3f& p : a.mesh.positions) lo = std::min(lo, (r * p).x()), hi = std::max(hi, (r * p).x());
    return double(hi - lo);
  };
  const double drawn = extent_x(square, 0);
  EXPECT_NEAR(drawn, 0.4, 0.01);
  EXPECT_NEAR(extent_x(turned, 0), drawn, 0.002);            // as wide as the drawing at yaw 0
  EXPECT_NEAR(extent_x(turned, 60), 2 * drawn, 0.1 * drawn);  // its own length, seen square-on
  // A body of revolution is the same from every yaw: left as it is.
  const Drawing vase = FromText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <path d="M40 20 H60 L70 80 H30 Z" fill="#48c"/></svg>)SVG",
                                256);
  InflateOptions revolve;
  revolve.shape = ShapePrior::kRevolve;
  const Asset3D upright = InflateDrawing(vase, revolve);
  revolve.drawing_yaw = 60;
  EXPECT_EQ(InflateDrawing(vase, revolve).mesh.positions, upright.mesh.positions);
}

}  // namespace
}  // namespace svg360
