// Visual hull micro-benchmarks (issue "Silhouettes and the visual hull engine"):
//  - hull field evaluation, per million points, on a 30-frame x 2-camera 800x600 turntable
//    capture of a still human-sized subject (60 views);
//  - the whole hull of that capture at 10, 5 and 2.5 mm on 2 threads (target: 5 mm under 2 s,
//    memory under 1 GB, halving the voxel well under 8x), and the same from the capture folder
//    (PNG masks decoded, distance fields, hull) as `turntable hull` runs it;
//  - the silhouette XOR of two 800x600 masks (paper Eq. 4's inner term).
// Run: tt_microbench --benchmark_filter=Hull
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>

#include <random>

#include <benchmark/benchmark.h>

#include "core/capture/capture.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/parallel.hpp"
#include "tests/hull/hull_scene.hpp"

namespace {

using namespace tt;
namespace fs = std::filesystem;

const test::TurntableScene& scene() {
  static const test::TurntableScene s = test::make_turntable_scene(30, 800, 600);
  return s;
}

hull::Piece scene_piece() {
  const auto& s = scene();
  hull::Piece p;
  p.name = "bench";
  for (size_t c = 0; c < s.cameras.size(); ++c)
    for (int t = 0; t < s.frames; ++t) {
      hull::View v;
      v.camera = s.cameras[c];
      v.camera_from_piece = s.cameras[c].world_to_camera * s.table_to_world[static_cast<size_t>(t)];
      v.silhouette = std::make_shared<const silhouette::Silhouette>(
          silhouette::Silhouette::from_mask(s.masks[c * static_cast<size_t>(s.frames) + static_cast<size_t>(t)]));
      p.views.push_back(std::move(v));
    }
  return p;
}

const hull::Piece& piece() {
  static const hull::Piece p = scene_piece();
  return p;
}

double peak_rss_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

// Field evaluation at random points of the subject's box (most near or inside the body).
void BM_HullFieldPerMillionPoints(benchmark::State& state) {
  const hull::HullField field({piece()}, 0.04);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-0.45, 0.45), uy(-0.3, 0.3), uz(0.0, 1.8);
  std::vector<Eigen::Vector3d> pts(1'000'000);
  for (auto& p : pts) p = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : pts) sum += field.value(p);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(pts.size()));
  state.counters["views"] = static_cast<double>(piece().views.size());
}
BENCHMARK(BM_HullFieldPerMillionPoints)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole hull (working volume, adaptive classification, corners, mesh) on 2 threads.
void BM_HullExtract(benchmark::State& state) {
  const ThreadLimit two(2);
  hull::Options opt;
  opt.voxel_m = static_cast<double>(state.range(0)) / 10000.0;  // range in 0.1 mm
  hull::Stats st;
  std::size_t tris = 0;
  for (auto _ : state) {
    const auto m = hull::extract({piece()}, opt, {}, &st);
    tris = m.triangles.size();
  }
  state.counters["voxel_mm"] = opt.voxel_m * 1e3;
  state.counters["triangles"] = static_cast<double>(tris);
  state.counters["surface_cells"] = static_cast<double>(st.surface_cells);
  state.counters["points"] = static_cast<double>(st.points_evaluated);
  state.counters["classify_s"] = st.seconds_classify;
  state.counters["points_s"] = st.seconds_points;
  state.counters["mesh_s"] = st.seconds_mesh;
  state.counters["box_s"] = st.seconds_box;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_HullExtract)->Arg(100)->Arg(50)->Arg(25)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

// As `turntable hull CAPTURE --voxel-mm 5` runs it: masks from PNG, distance fields, hull.
void BM_HullFromCaptureFolder5mm(benchmark::State& state) {
  const auto& s = scene();
  const fs::path root = fs::temp_directory_path() / ("tt_hull_bench_" + std::to_string(::getpid()));
  capture::Capture cap;
  cap.root = root;
  cap.cameras = s.cameras;
  for (int t = 0; t < s.frames; ++t) cap.frames.push_back({t, s.table_to_world[static_cast<size_t>(t)]});
  capture::write_capture_json(cap);
  for (size_t c = 0; c < s.cameras.size(); ++c)
    for (int t = 0; t < s.frames; ++t)
      capture::write_mask(cap, static_cast<int>(c), t, s.masks[c * static_cast<size_t>(s.frames) + static_cast<size_t>(t)]);
  const ThreadLimit two(2);
  std::vector<int> frames;
  for (int t = 0; t < s.frames; ++t) frames.push_back(t);
  hull::Options opt;
  opt.voxel_m = 0.005;
  for (auto _ : state) {
    const auto c = capture::read_capture(root);
    const auto sils = silhouette::load_silhouettes(c, c.reconstruct_cameras(), frames, 0.f, {}, {});
    const std::vector<hull::Piece> pieces{hull::capture_piece(c, sils)};
    const auto m = hull::extract(pieces, opt, {});
    benchmark::DoNotOptimize(m.vertices.data());
  }
  state.counters["peak_rss_MB"] = peak_rss_mb();
  std::error_code ec;
  fs::remove_all(root, ec);
}
BENCHMARK(BM_HullFromCaptureFolder5mm)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

void BM_HullSilhouetteXor800x600(benchmark::State& state) {
  const cv::Mat& a = scene().masks[0];
  const cv::Mat& b = scene().masks[1];
  long long n = 0;
  for (auto _ : state) {
    n = silhouette::xor_count(a, b);
    benchmark::DoNotOptimize(n);
  }
  state.counters["xor_px"] = static_cast<double>(n);
}
BENCHMARK(BM_HullSilhouetteXor800x600);

}  // namespace
