// `svg360 bench-splat`: times CPU splatting of a Gaussian asset over a grid of views (issue:
// 51 views at 512 px of 500 000 Gaussians), against the triangle rasterizer on the mesh the
// Gaussians were made from, and with one thread against all, in the same run.
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>

#include "svg360/exe/commands.h"
#include "svg360/lift/export.h"
#include "svg360/import/gaussian_ply_reader.h"
#include "svg360/lift/inflate/inflate.h"
#include "svg360/render/splat.h"
#include <thread>

namespace svg360::cli {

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

Action AddBenchSplatCommand(CLI::App& cmd, const GlobalOptions& global) {
  struct State {
    std::string input, ply, json_out, grid = "default", filter = "antialiased";
    size_t count = 530000;  // the lattice rounds per triangle: about 526 000 on the bundled dolphin
    int size = 512;
    bool single_thread = true;
  };
  auto state = std::make_shared<State>();
  cmd.add_option("input", state->input, "SVG to lift (its mesh is the baseline; its Gaussians are splatted)")->required();
  cmd.add_option("--count", state->count, "Gaussians to make from the lifted surface")->capture_default_str();
  cmd.add_option("--ply", state->ply, "splat this PLY instead (our axes, already in object units)");
  cmd.add_option("--size", state->size, "view side in pixels")->capture_default_str();
  cmd.add_option("--grid", state->grid, "views (see svg360 run --help)")->capture_default_str();
  cmd.add_flag("!--no-single-thread", state->single_thread, "skip the one-thread run (it takes as long as the rest)");
  cmd.add_option("--splat-filter", state->filter, "reference | antialiased")->capture_default_str();
  cmd.add_option("--json", state->json_out, "also write the figures to this JSON file");
  return [state, &global]() {
    const std::vector<ViewAngle> views = ParseGrid(state->grid);
    InputOptions input;
    input.size = state->size;
    const Drawing drawing = LoadDrawing(state->input, input);
    Asset3D mesh = InflateDrawing(drawing, InflateOptions{});
    FitFrame(mesh, FrameMode::kFit);

    Asset3D gaussians = mesh;
    gaussians.mesh = Mesh{};
    gaussians.bodies.clear();
    auto t = Clock::now();
    double read_seconds = 0;
    if (state->ply.empty()) {
      gaussians.gaussians = GaussiansFromAsset(mesh, state->count);
    } else {
      gaussians.gaussians = ReadGaussianPly(state->ply, PlyAxes::kDetect);
      read_seconds = Since(t);
    }
    const double make_seconds = Since(t);
    const double after_load_mib = PeakMib();

    RenderOptions splat;
    splat.splat_filter = ValueNamed(kSplatFilterNames, state->filter, "--splat-filter");
    // Warm-up (first-touch allocations) and the tile statistics of view 0.
    SplatStats stats;
    SplatView(gaussians.gaussians, CameraFor(gaussians, views[0]), splat, &stats);
    RenderOptions raster;  // the pipeline's defaults: 3x3 supersampling, per-sample labels
    const int threads = global.threads > 0 ? global.threads : int(std::thread::hardware_concurrency());
    Timing splat_all, splat_one, raster_all;
    {
      tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
      splat_all = RenderAll(gaussians, views, splat);
      raster_all = RenderAll(mesh, views, raster);
    }
    if (state->single_thread) {
      tbb::global_control control(tbb::global_control::max_allowed_parallelism, 1);
      splat_one = RenderAll(gaussians, views, splat);
    }
    nlohmann::json j = {{"input", state->input},
                        {"gaussians", gaussians.gaussians.size()},
                        {"triangles", mesh.mesh.faces.size()},
                        {"views", views.size()},
                        {"size", state->size},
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
    if (state->single_thread) {
      j["splat_one_thread_wall_s"] = splat_one.wall;
      j["thread_speedup"] = splat_one.wall / splat_all.wall;
    }
    std::printf("%zu Gaussians (from %zu triangles), %zu views at %d px, %d threads, %s filter\n", gaussians.gaussians.size(),
                mesh.mesh.faces.size(), views.size(), state->size, threads, ToString(splat.splat_filter).c_str());
    std::printf("  splat:      %.2f s wall, %.3f s median per view (%zu tile entries in view 0)\n", splat_all.wall,
                splat_all.Median(), stats.tile_entries);
    std::printf("  rasterizer: %.2f s wall, %.3f s median per view (same views, 3x3 supersampled mesh)\n", raster_all.wall,
                raster_all.Median());
    std::printf("  splat / rasterizer: %.2fx\n", splat_all.wall / raster_all.wall);
    if (state->single_thread) {
      std::printf("  splat on 1 thread: %.2f s wall (%.2fx speed-up on %d)\n", splat_one.wall, splat_one.wall / splat_all.wall,
                  threads);
    }
    std::printf("  Gaussians made/read in %.2f s; peak memory %.0f MiB (%.0f after loading)\n", make_seconds, PeakMib(),
                after_load_mib);
    if (!state->json_out.empty()) std::ofstream(state->json_out) << j.dump(2) << "\n";
    return 0;
  };
}

}  // namespace svg360::cli
