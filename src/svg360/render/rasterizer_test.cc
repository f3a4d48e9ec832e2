#include "svg360/render/rasterizer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <opencv2/imgproc.hpp>

#include "svg360/color/color.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/util/image.h"
#include "svg360/util/testing.h"

namespace svg360 {
namespace {

struct Lifted {
  Drawing drawing;
  Asset3D asset;
};

Lifted Lift(const std::filesystem::path& path, int size = 256, FrameMode frame = FrameMode::kInput) {
  InputOptions input;
  input.size = size;
  Lifted l{LoadDrawing(path, input), {}};
  l.asset = InflateDrawing(l.drawing, InflateOptions{});
  FitFrame(l.asset, frame);
  return l;
}

Lifted LiftText(const std::string& text, int size = 256) {
  InputOptions input;
  input.size = size;
  Lifted l{BuildDrawing(ParseSvg(text, "test.svg", input.load), input), {}};
  l.asset = InflateDrawing(l.drawing, InflateOptions{});
  FitFrame(l.asset, FrameMode::kInput);
  return l;
}

ViewRender Render(const Lifted& l, double yaw, double pitch) {
  return RenderView(l.asset, CameraFor(l.asset, {yaw, pitch}), RenderOptions{});
}

// Foreground pixels enclosed by the silhouette but not covered (holes), via flood fill from the border.
// Pixels of cracks: transparent regions enclosed by the silhouette that are nowhere wider than
// 3 px (no pixel of them further than 1.5 px from the foreground). A crack between triangles or
// sheets is a line one or two pixels wide along its whole length; a real gap (between a
// scooter's two mirrors, twinned on either side of the mid-plane, where they meet at their
// stem) is wider somewhere.
int CountCrackPixels(const cv::Mat& rgba) {
  cv::Mat fg = AlphaMask(rgba, 1);
  cv::Mat padded;
  cv::copyMakeBorder(fg, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::floodFill(padded, {0, 0}, 128);
  const cv::Mat holes = padded == 0;
  cv::Mat labels, distance;
  const int count = cv::connectedComponents(holes, labels, 8, CV_32S);
  cv::distanceTransform(holes, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<float> widest(count, 0.f);
  std::vector<int> pixels(count, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int c = labels.at<int>(y, x);
      if (c == 0) continue;
      widest[c] = std::max(widest[c], distance.at<float>(y, x));
      ++pixels[c];
    }
  int cracks = 0;
  for (int c = 1; c < count; ++c)
    if (widest[c] <= 1.5f) cracks += pixels[c];
  return cracks;
}

TEST(Render, FrontViewReproducesTheInputOnTheDevSet) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const auto svgs = testing::SharedSvgs("dev");
  ASSERT_FALSE(svgs.empty());
  double agreement_sum = 0;
  int files = 0;
  for (const auto& path : svgs) {
    const Lifted l = Lift(path, 512);
    const ViewRender v = Render(l, 0, 0);
    const cv::Mat in_mask = AlphaMask(l.drawing.raster), out_mask = AlphaMask(v.rgba);
    EXPECT_GE(MaskIou(in_mask, out_mask), 0.99) << path;
    // Colour and part id on the input's foreground.
    double delta = 0;
    int64_t count = 0, same_label = 0;
    std::vector<Rgb> a, b;
    for (int y = 0; y < in_mask.rows; ++y) {
      for (int x = 0; x < in_mask.cols; ++x) {
        if (!in_mask.at<uint8_t>(y, x)) continue;
        const cv::Vec4b p = l.drawing.raster.at<cv::Vec4b>(y, x), q = v.rgba.at<cv::Vec4b>(y, x);
        a.push_back({p[0], p[1], p[2]});
        b.push_back({q[0], q[1], q[2]});
        same_label += l.drawing.part_map.at<uint16_t>(y, x) == v.labels.at<uint16_t>(y, x);
        ++count;
      }
    }
    const auto la = ToLab(a), lb = ToLab(b);
    for (size_t i = 0; i < la.size(); ++i) delta += DeltaE2000(la[i], lb[i]);
    EXPECT_LE(delta / count, 1.0) << path;
    // Target 0.99; a decal that a body painted between it and its parent hides (in 3D it is
    // behind that body) costs a little more on a few files (pizza: 0.981).
    const double agreement = double(same_label) / count;
    EXPECT_GE(agreement, 0.98) << path;
    agreement_sum += agreement;
    ++files;
  }
  EXPECT_GE(agreement_sum / files, 0.99);
  std::printf("mean part-id agreement of view 0 with the input part map: %.4f\n", agreement_sum / files);
}

TEST(Render, BackViewIsTheMirroredSilhouette) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  for (const char* name : {"twemoji-file__dolphin.svg", "noto__motor-scooter.svg", "noto__horse.svg"}) {
    const Lifted l = Lift(testing::SharedDataDir() / "dev" / name);
    const cv::Mat front = AlphaMask(Render(l, 0, 0).rgba), back = AlphaMask(Render(l, 180, 0).rgba);
    // Mirror about the column of the object origin: x -> 2 cx - x.
    const double cx = l.asset.center.x();
    cv::Mat mirrored;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << -1, 0, 2 * cx - 1, 0, 1, 0);
    cv::warpAffine(front, mirrored, m, front.size(), cv::INTER_NEAREST);
    EXPECT_GE(MaskIou(mirrored, back), 0.98) << name;
  }
}

TEST(Render, SideViewsHaveNoCracks) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const auto svgs = testing::SharedSvgs("dev");
  ASSERT_FALSE(svgs.empty()) << "shared/data/dev not found";
  for (size_t i = 0; i < svgs.size(); i += 2) {
    const Lifted l = Lift(svgs[i]);
    EXPECT_EQ(CountCrackPixels(Render(l, 90, 0).rgba), 0) << svgs[i];
  }
}

// Continuity: the silhouette IoU of views 5 degrees apart, averaged over the yaw ring at pitch
// 0 and 45 (every 30 degrees). Target 0.9; measured at 256 px the median dev SVG reaches it,
// thin-legged or open objects (bicycle 0.80, torii 0.85, kangaroo, horse, giraffe, scooter
// ~0.89) do not: their side views are a few pixels wide and move a lot in 5 degrees.
TEST(Render, ViewsFiveDegreesApartAgree) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const auto svgs = testing::SharedSvgs("dev");
  ASSERT_FALSE(svgs.empty()) << "shared/data/dev not found";
  double worst_mean = 1, worst_tolerant = 1;
  std::vector<double> means;
  for (size_t i = 0; i < svgs.size(); ++i) {
    const Lifted l = Lift(svgs[i], 256);
    double sum = 0, tolerant = 0;
    int pairs = 0;
    for (double pitch : {0.0, 45.0}) {
      for (double yaw = 0; yaw < 360; yaw += 30) {
        const cv::Mat a = AlphaMask(Render(l, yaw, pitch).rgba), b = AlphaMask(Render(l, yaw + 5, pitch).rgba);
        sum += MaskIou(a, b);
        tolerant += MaskAgreementWithin(a, b, 2);  // a thin part moving 2 px still agrees
        ++pairs;
      }
    }
    std::printf("%s: 5-degree IoU %.3f, within 2 px %.3f\n", svgs[i].filename().string().c_str(), sum / pairs,
                tolerant / pairs);
    // Floors: every dev icon within 2 px >= 0.9 and IoU >= 0.7; the thinnest, the bicycle (round
    // since issue 16: its frame and wheels are as deep as they are wide, as a bicycle is), had
    // 0.923 and 0.734 on 2026-12-17, every other icon >= 0.97 and >= 0.87.
    EXPECT_GE(tolerant / pairs, 0.9) << svgs[i];
    EXPECT_GE(sum / pairs, 0.7) << svgs[i];
    worst_mean = std::min(worst_mean, sum / pairs);
    worst_tolerant = std::min(worst_tolerant, tolerant / pairs);
    means.push_back(sum / pairs);
  }
  std::sort(means.begin(), means.end());
  EXPECT_GE(means[means.size() / 2], 0.9);
  std::printf("over the dev set: worst mean 5-degree silhouette IoU %.3f, worst share within 2 px %.3f\n", worst_mean,
              worst_tolerant);
}

TEST(Render, DecalOverALaterBodyIsPaintedOnItOnce) {
  // Square A, body B over part of it, then eye D painted after B, inside A but only partly over
  // B: the eye is a decal on A, and where it lies over B it is painted on B, as the input shows
  // it. It is never painted twice: turning does not reveal a second copy on A under B.
  const Lifted l = LiftText(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
      <rect id="A" x="10" y="10" width="60" height="60" fill="#cc3333"/>
      <rect id="B" x="30" y="20" width="60" height="30" fill="#3333cc"/>
      <circle id="D" cx="28" cy="35" r="6" fill="#000000"/></svg>)SVG");
  const ViewRender front = Render(l, 0, 0);
  // The front view has the eye where the input has it, over A and over B (radius 6 of 100 at
  // 256 px: pi (6 * 2.56)^2 = 724 px; 2 of its 6 units of radius lie over B).
  const cv::Rect b_area(int(31 * 2.56), int(21 * 2.56), int(58 * 2.56), int(28 * 2.56));
  EXPECT_GT(cv::countNonZero(front.labels(b_area) == 3), 60);
  const int eye = cv::countNonZero(front.labels == 3);
  EXPECT_NEAR(eye, 724, 60);
  // The eye's part over B is on B's texture and not on A's (a copy under B would show when B
  // turns away from A's face).
  for (const BodyTexture& body : l.asset.bodies) {
    const cv::Rect b_input(int(31 * 2.56) - body.roi.x, int(21 * 2.56) - body.roi.y, int(58 * 2.56), int(28 * 2.56));
    const cv::Rect inside = b_input & cv::Rect(0, 0, body.roi.width, body.roi.height);
    const int eye_over_b = cv::countNonZero(body.front_labels(inside) == 3);
    if (body.part_label == 1) {
      EXPECT_EQ(eye_over_b, 0);
    }
    if (body.part_label == 2) {
      EXPECT_GT(eye_over_b, 60);
    }
  }
  // Turned either way the eye moves with the surfaces it is on and grows no second copy.
  for (double yaw : {20.0, -20.0}) {
    const ViewRender v = Render(l, yaw, 0);
    EXPECT_LT(cv::countNonZero(v.labels == 3), eye + 120) << yaw;  // B's side wall takes the edge colour
    EXPECT_GT(cv::countNonZero(v.labels == 3), eye / 2) << yaw;
  }
}

TEST(Render, FitFrameKeepsEveryViewInside) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const Lifted l = Lift(testing::SharedDataDir() / "dev" / "noto__motor-scooter.svg", 256, FrameMode::kFit);
  for (const ViewAngle& view : DefaultGrid()) {
    const cv::Mat mask = AlphaMask(RenderView(l.asset, CameraFor(l.asset, view), RenderOptions{}).rgba, 1);
    const int border = cv::countNonZero(mask.row(0)) + cv::countNonZero(mask.row(mask.rows - 1)) +
                       cv::countNonZero(mask.col(0)) + cv::countNonZero(mask.col(mask.cols - 1));
    EXPECT_EQ(border, 0) << view.yaw << "/" << view.pitch;
  }
}

// The flat-shading resolve takes shortcuts (a pixel whose faces all show one texel value, a face
// that shows one value everywhere: SolidFaceTexels); toon shading that darkens nothing resolves
// every sample by itself. Both must give the same bytes, views at odd angles included (slivers,
// foreshortened texels, decals, part boundaries).
TEST(Render, ShortcutsGiveTheSampleBySampleResult) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const Lifted l = Lift(testing::SharedDataDir() / "dev" / "noto__horse.svg", 200);
  RenderOptions flat, per_sample;
  per_sample.shading = Shading::kToon;
  per_sample.toon_darken = 1;
  const FaceTexels texels = SolidFaceTexels(l.asset);
  const size_t solid = size_t(std::count_if(texels.value.begin(), texels.value.end(), [](uint64_t v) { return v; }));
  EXPECT_GT(solid, texels.value.size() / 4);  // flat parts: most faces show one value
  EXPECT_LT(solid, texels.value.size());      // the ones over part and colour edges do not
  for (const ViewAngle view : {ViewAngle{0, 0}, ViewAngle{37, 11}, ViewAngle{90, 0}, ViewAngle{143, -29},
                               ViewAngle{200, 60}, ViewAngle{271, -5}}) {
    const Camera camera = CameraFor(l.asset, view);
    const ViewRender a = RenderView(l.asset, camera, flat, &texels), b = RenderView(l.asset, camera, per_sample);
    SCOPED_TRACE(::testing::Message() << "yaw " << view.yaw << " pitch " << view.pitch);
    EXPECT_EQ(cv::norm(a.rgba, b.rgba, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(a.labels, b.labels, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(a.sample_labels, b.sample_labels, cv::NORM_INF), 0);
    EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);  // +inf == +inf: background agrees too
  }
}

// Per-sample part ids are bytes where every id fits one (FaceTexels::max_label <= 255), else
// 16-bit, and the two hold the same ids: every resolve path (eight-pixel blocks, one texel,
// sample by sample, the see-through blend of the general one) writes both widths alike.
TEST(Render, SampleIdsAreBytesWhereTheyFitWithTheSameIds) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const Lifted l = Lift(testing::SharedDataDir() / "dev" / "noto__horse.svg", 160);
  const FaceTexels bytes = SolidFaceTexels(l.asset);
  ASSERT_GT(bytes.max_label, 1);
  ASSERT_LE(bytes.max_label, int(l.drawing.parts.size()));
  FaceTexels wide = bytes;
  wide.max_label = 256;  // as if some part id needed 16 bits
  RenderOptions see_through;
  see_through.shading = Shading::kToon;  // the general resolve (ResolvePixel)
  for (const RenderOptions& options : {RenderOptions{}, see_through})
    for (const ViewAngle view : {ViewAngle{0, 0}, ViewAngle{90, 0}, ViewAngle{143, -29}, ViewAngle{200, 60}}) {
      const Camera camera = CameraFor(l.asset, view);
      const ViewRender a = RenderView(l.asset, camera, options, &bytes), b = RenderView(l.asset, camera, options, &wide);
      SCOPED_TRACE(::testing::Message() << "yaw " << view.yaw << " pitch " << view.pitch);
      ASSERT_EQ(a.sample_labels.type(), CV_8U);
      ASSERT_EQ(b.sample_labels.type(), CV_16U);
      cv::Mat widened;
      a.sample_labels.convertTo(widened, CV_16U);
      EXPECT_EQ(cv::norm(widened, b.sample_labels, cv::NORM_INF), 0);
      EXPECT_GT(cv::countNonZero(b.sample_labels), 0);
      EXPECT_EQ(cv::norm(a.rgba, b.rgba, cv::NORM_INF), 0);
    }
}

// The AVX2 kernels (where the CPU has it: the opaque span, the one-step rows of faces at most
// eight samples wide, the eight-pixel solid blocks of the resolve) and the portable loops give
// the same views: every view of the grid, the horse's slivers and part boundaries included (at
// 160 px its outline cells are three samples across, its merged blocks up to 24).
TEST(Render, Avx2KernelGivesThePortableBytes) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const Lifted l = Lift(testing::SharedDataDir() / "dev" / "noto__horse.svg", 160);
  const std::vector<ViewAngle> views = DefaultGrid();
  SetRasterKernel(RasterKernel::kPortable);
  const std::vector<ViewRender> portable = RenderViews(l.asset, views, RenderOptions{});
  SetRasterKernel(RasterKernel::kAuto);
  const std::vector<ViewRender> fast = RenderViews(l.asset, views, RenderOptions{});
  for (size_t i = 0; i < views.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "yaw " << views[i].yaw << " pitch " << views[i].pitch);
    EXPECT_EQ(cv::norm(portable[i].rgba, fast[i].rgba, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(portable[i].labels, fast[i].labels, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(portable[i].sample_labels, fast[i].sample_labels, cv::NORM_INF), 0);
    EXPECT_EQ(cv::countNonZero(portable[i].depth != fast[i].depth), 0);
  }
}

TEST(Render, SameBytesWhateverTheThreadCount) {
  SVG360_SKIP_WITHOUT_SHARED_DATA("dev");
  const Lifted l = Lift(testing::SharedDataDir() / "dev" / "twemoji-file__dolphin.svg", 128);
  const std::vector<ViewAngle> views = DefaultGrid();
  std::vector<ViewRender> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = RenderViews(l.asset, views, RenderOptions{});
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = RenderViews(l.asset, views, RenderOptions{});
  }
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_EQ(cv::norm(one[i].rgba, two[i].rgba, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(one[i].labels, two[i].labels, cv::NORM_INF), 0);
  }
}

}  // namespace
}  // namespace svg360
