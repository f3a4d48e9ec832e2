// `svg360 bench-splat`'s work (bench_splat.h).
#include "svg360/eval/bench_splat.h"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "svg360/import/gaussian_ply_reader.h"
#include "svg360/lift/export.h"
#include "svg360/pipeline/pipeline.h"
#include "svg360/render/splat.h"
#include "svg360/util/error.h"

namespace svg360 {

namespace {


using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double PeakMib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

struct Timing {
  double wall = 0;
  std::vector<double> per_view;  // seconds of each view's own render (CPU of its thread)
  double Median() const {
    std::vector<double> v = per_view;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }
};

// Renders every view the way the pipeline does (views in parallel, each splat internally
// parallel too) and times it.
Timing RenderAll(const Asset3D& asset, const std::vector<ViewAngle>& views, const RenderOptions& options) {
  Timing t;
  t.per_view.resize(views.size());
  const auto start = Clock::now();
  const FaceTexels texels = SolidFaceTexels(asset);  // as the pipeline: once for all views
  tbb::parallel_for(size_t(0), views.size(), [&](size_t i) {
    const auto tv = Clock::now();
    RenderView(asset, CameraFor(asset, views[i]), options, &texels);
    t.per_view[i] = Since(tv);
  });
  t.wall = Since(start);
  return t;
}

}  // namespace

void SplatBenchOptions::Check() const {
  CheckOption(count > 0, "--count", "must be positive");
  CheckOption(filter != SplatFilter::kAuto, "--splat-filter", "must be reference or antialiased");
}

nlohmann::json RunSplatBench(const SplatBenchOptions& options) {
  options.Check();
  RunOptions run;  // the lift as `svg360 run` makes it, framed to fit the input's canvas
  run.input.size = options.size;
  run.grid = options.grid;
  run.frame = FrameMode::kFit;
  run.threads = options.threads;
  const StageResults lifted = RunInputAndLift(options.input, run);
  const std::vector<ViewAngle>& views = lifted.views;
  const Asset3D& mesh = lifted.asset;

  Asset3D gaussians = mesh;
  gaussians.mesh = Mesh{};
  gaussians.bodies.clear();
  auto t = Clock::now();
  double read_seconds = 0;
  if (options.ply.empty()) {
    gaussians.gaussians = GaussiansFromAsset(mesh, options.count);
  } else {
    gaussians.gaussians = ReadGaussianPly(options.ply, PlyAxes::kDetect);
    read_seconds = Since(t);
  }
  const double make_seconds = Since(t);
  const double after_load_mib = PeakMib();

  RenderOptions splat;
  splat.splat_filter = options.filter;
  // Warm-up (first-touch allocations) and the tile statistics of view 0.
  SplatStats stats;
  SplatView(gaussians.gaussians, CameraFor(gaussians, views[0]), splat, &stats);
  RenderOptions raster;  // the pipeline's defaults: 3x3 supersampling, per-sample labels
  const int threads = options.threads > 0 ? options.threads : int(std::thread::hardware_concurrency());
  Timing splat_all, splat_one, raster_all;
  {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    splat_all = RenderAll(gaussians, views, splat);
    raster_all = RenderAll(mesh, views, raster);
  }
  if (options.single_thread) {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, 1);
    splat_one = RenderAll(gaussians, views, splat);
  }
  nlohmann::json j = {{"input", options.input.string()},
                      {"gaussians", gaussians.gaussians.size()},
                      {"triangles", mesh.mesh.faces.size()},
                      {"views", views.size()},
                      {"size", options.size},
                      {"threads", threads},
                      {"splat_filter", ToString(splat.splat_filter)},
                      {"make_or_read_s", make_seconds},
                      {"ply_read_s", read_seconds},
                      {"splat_wall_s", splat_all.wall},
                      {"splat_view_median_s", splat_all.Median()},
                      {"raster_wall_s", raster_all.wall},
                      {"raster_view_median_s", raster_all.Median()},
                      {"splat_over_raster", splat_all.wall / raster_all.wall},
                      {"view0_tile_entries", stats.tile_entries},
                      {"view0_visible", stats.visible},
                      {"peak_mib_after_load", after_load_mib},
                      {"peak_mib", PeakMib()}};
  if (options.single_thread) {
    j["splat_one_thread_wall_s"] = splat_one.wall;
    j["thread_speedup"] = splat_one.wall / splat_all.wall;
  }
  std::printf("%zu Gaussians (from %zu triangles), %zu views at %d px, %d threads, %s filter\n", gaussians.gaussians.size(),
              mesh.mesh.faces.size(), views.size(), options.size, threads, ToString(splat.splat_filter).c_str());
  std::printf("  splat:      %.2f s wall, %.3f s median per view (%zu tile entries in view 0)\n", splat_all.wall,
              splat_all.Median(), stats.tile_entries);
  std::printf("  rasterizer: %.2f s wall, %.3f s median per view (same views, 3x3 supersampled mesh)\n", raster_all.wall,
              raster_all.Median());
  std::printf("  splat / rasterizer: %.2fx\n", splat_all.wall / raster_all.wall);
  if (options.single_thread) {
    std::printf("  splat on 1 thread: %.2f s wall (%.2fx speed-up on %d)\n", splat_one.wall, splat_one.wall / splat_all.wall,
                threads);
  }
  std::printf("  Gaussians made/read in %.2f s; peak memory %.0f MiB (%.0f after loading)\n", make_seconds, PeakMib(),
              after_load_mib);
  return j;
}

}  // namespace svg360
