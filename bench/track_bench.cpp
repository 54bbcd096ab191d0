// Joint tracking benchmarks (issue "Joint tracking").
//  Micro:  rasterise one 800x600 silhouette of the mannequin (CPU back end), the XOR of two
//          800x600 masks, LBS of the mannequin's vertices.
//  Figures (each runs once and prints its numbers; all on synthetic captures written by
//  synth::generate, tracked with the true rest shape and weights of the mannequin):
//   TrackWobble / TrackPlaid: 30 frames x 2 cameras 800x600, initialised with frame 0's true
//          pose in every frame (the paper's start), fast optimiser on 2 threads; mean absolute
//          joint-angle error over all freedoms and frames (targets: wobble < 2°, plaid < 4°),
//          feet drift (target < 1 cm) and the wall time of the pass (target < 8 s on 2 cores).
//   TrackFastVsPowell: true pose + 10° noise on arms and back, 4 frames x 2 cameras 800x600,
//          fast versus Powell (up to 10 iterations over all 4 x 34 parameters) in the same run:
//          final E_sil (target fast <= Powell) and the speed-up (target >= 20x), both for the
//          whole runs and to the time the fast optimiser first reached Powell's final E_sil.
// Run: tt_microbench --benchmark_filter=Track
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>

#include <benchmark/benchmark.h>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/synth/synth.hpp"
#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/track/tracker.hpp"
#include "core/util/file_io.hpp"
#include "core/util/parallel.hpp"

namespace {

using namespace tt;
namespace fs = std::filesystem;

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct SynthCase {
  fs::path folder;
  capture::Capture cap;
  track::TrackInput input;
  std::vector<Eigen::VectorXd> truth;
};

/// A synthetic capture of the mannequin in /tmp (generated once per motion and size).
const SynthCase& synth_case(const std::string& motion, int frames, int width, int height) {
  static std::map<std::string, SynthCase> cache;
  const std::string key = motion + "_" + std::to_string(frames) + "_" + std::to_string(width);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  SynthCase c;
  c.folder = fs::temp_directory_path() / ("tt_track_bench_" + key);
  synth::SynthOptions o;
  o.motion = synth::parse_motion(motion);
  o.frames = frames;
  o.width = width;
  o.height = height;
  o.colour_samples = 0;
  const auto t0 = std::chrono::steady_clock::now();
  synth::generate(o, synth::mannequin(), c.folder, JobContext{});
  std::printf("[track bench] synth %s: %d frames %dx%d in %.1f s\n", motion.c_str(), frames, width, height,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  c.cap = capture::read_capture(c.folder);
  c.input = track::make_track_input(c.cap);
  const auto& s = synth::mannequin().model.skeleton;
  const nlohmann::json gt = read_json(c.folder / "ground_truth" / "joint_angles.json");
  for (const auto& f : gt.at("frames")) c.truth.push_back(body::pose_from_json(s, f.at("pose"), "joint_angles.json"));
  return cache.emplace(key, std::move(c)).first->second;
}

double mean_abs_rotation_error(const body::Skeleton& s, const std::vector<Eigen::VectorXd>& a,
                               const std::vector<Eigen::VectorXd>& b, double* worst = nullptr) {
  double sum = 0, w = 0;
  int n = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    int i = 0;
    for (const auto& bone : s.bones)
      for (const auto& d : bone.dofs) {
        if (d.type == body::DofType::kRotation) {
          const double e = std::abs(a[t][i] - b[t][i]);
          sum += e;
          w = std::max(w, e);
          ++n;
        }
        ++i;
      }
  }
  if (worst) *worst = w;
  return sum / std::max(n, 1);
}

void BM_TrackRasteriseSilhouette(benchmark::State& state) {
  const auto& subj = synth::mannequin();
  const auto& c = synth_case("wobble", 2, 800, 600);
  const auto posed = body::pose_mesh(subj.model, c.truth[0]).vertices;
  const auto r = track::make_silhouette_renderer(track::RenderBackend::kCpu, subj.model.rest);
  track::MaskBuffer buf;
  for (auto _ : state) {
    r->render(posed, c.input.camera(0), c.input.camera_from_table(0, 0), buf);
    benchmark::DoNotOptimize(buf.mask.data);
  }
  state.counters["vertices"] = static_cast<double>(posed.size());
  state.counters["pixels"] = cv::countNonZero(buf.mask);
}
BENCHMARK(BM_TrackRasteriseSilhouette)->Unit(benchmark::kMillisecond);

void BM_TrackXor800x600(benchmark::State& state) {
  const auto& c = synth_case("wobble", 2, 800, 600);
  const track::InputMask in = track::prepare_input_mask(c.input.masks[0][0]);
  track::MaskBuffer model;
  model.mask = c.input.masks[1][0].clone();
  model.box = track::nonzero_box(model.mask);
  long long x = 0;
  for (auto _ : state) benchmark::DoNotOptimize(x = track::xor_count(model, in));
  state.counters["xor_px"] = static_cast<double>(x);
}
BENCHMARK(BM_TrackXor800x600)->Unit(benchmark::kMicrosecond);

void BM_TrackLbs(benchmark::State& state) {
  const auto& m = synth::mannequin().model;
  const auto H = body::skinning_transforms(m.skeleton, body::forward_kinematics(m.skeleton, synth::mannequin().base_pose));
  for (auto _ : state) {
    auto v = body::skin_vertices(m.rest.vertices, m.weights, H);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["vertices"] = static_cast<double>(m.rest.vertices.size());
}
BENCHMARK(BM_TrackLbs)->Unit(benchmark::kMicrosecond);

void track_motion(benchmark::State& state, const std::string& motion, double target_deg) {
  const auto& c = synth_case(motion, 30, 800, 600);
  const auto& model = synth::mannequin().model;
  for (auto _ : state) {
    ThreadLimit two(2);
    const double cpu0 = cpu_seconds();
    const track::TrackResult r = track::track(model, c.input, {c.truth[0]}, track::TrackOptions{}, JobContext{});
    const double cpu = cpu_seconds() - cpu0;
    double worst = 0;
    const double err0 = mean_abs_rotation_error(model.skeleton, std::vector<Eigen::VectorXd>(c.truth.size(), c.truth[0]), c.truth);
    const double err = mean_abs_rotation_error(model.skeleton, r.poses, c.truth, &worst);
    const track::TrackProblem p(model, c.input, {});
    double drift = 0;
    for (size_t t = 0; t < r.poses.size(); ++t) {
      const auto a = p.foot_points(r.poses[t]), b = p.foot_points(c.truth[t]);
      for (size_t i = 0; i < a.size(); ++i) drift = std::max(drift, (a[i] - b[i]).norm());
    }
    const double truth_sil = p.energy(c.truth).sil;
    state.counters["err_deg"] = err;
    state.counters["drift_cm"] = 100 * drift;
    state.counters["wall_s"] = r.seconds;
    std::printf("[track bench] %s 30x2 800x600, fast on 2 threads: %.2f s wall (%.2f s CPU, target < 8 s), "
                "%ld frame renders; E_sil %.5f -> %.5f (truth %.5f), E %.5f -> %.5f; joint-angle error %.2f -> %.2f deg "
                "mean (worst %.1f, target < %.0f); feet drift max %.2f cm (target < 1)\n",
                motion.c_str(), r.seconds, cpu, r.evaluations, r.initial.sil, r.final.sil, truth_sil, r.initial.total,
                r.final.total, err0, err, worst, target_deg, 100 * drift);
  }
}
void BM_TrackWobble(benchmark::State& state) { track_motion(state, "wobble", 2); }
void BM_TrackPlaid(benchmark::State& state) { track_motion(state, "plaid", 4); }
BENCHMARK(BM_TrackWobble)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_TrackPlaid)->Iterations(1)->Unit(benchmark::kSecond);

void BM_TrackFastVsPowell(benchmark::State& state) {
  const auto& c = synth_case("wobble", 4, 800, 600);
  const auto& model = synth::mannequin().model;
  const auto& s = model.skeleton;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::vector<Eigen::VectorXd> init = c.truth;
  for (auto& th : init)
    for (int b = 0; b < s.bone_count(); ++b) {
      const std::string& n = s.bones[b].name;
      const bool arm_or_back = n.find("humerus") != std::string::npos || n.find("radius") != std::string::npos ||
                               n.find("clavicle") != std::string::npos || n.find("back") != std::string::npos ||
                               n.find("thorax") != std::string::npos || n.find("lowerback") != std::string::npos ||
                               n.find("upperback") != std::string::npos;
      if (!arm_or_back) continue;
      for (size_t j = 0; j < s.bones[b].dofs.size(); ++j) th[s.dof_offset(b) + j] += noise(rng);
    }
  for (auto _ : state) {
    ThreadLimit two(2);
    track::TrackOptions fo, po;
    po.optimizer = track::Optimizer::kPowell;
    po.powell.max_iterations = 10;
    const track::TrackResult f = track::track(model, c.input, init, fo, JobContext{});
    const track::TrackResult w = track::track(model, c.input, init, po, JobContext{});
    // "Sooner": Powell's wall time against the time the fast optimiser first reached Powell's
    // final E_sil at full resolution (its whole run when it never did).
    double reach = f.seconds;
    for (const auto& c : f.curve)
      if (c.level_factor == 1 && c.iteration > 0 && c.energy.sil <= w.final.sil) {
        reach = c.seconds;
        break;
      }
    state.counters["speedup_total"] = w.seconds / f.seconds;
    state.counters["speedup_to_powell_energy"] = w.seconds / reach;
    std::printf("[track bench] truth + 10 deg on arms/back, 4x2 800x600, 2 threads: fast E_sil %.5f (E %.5f) in %.2f s, "
                "powell (%d iterations, %ld frame renders) E_sil %.5f (E %.5f) in %.2f s: fast %s; whole runs %.0fx, "
                "to Powell's final E_sil %.0fx sooner (%.2f s) (targets <= and >= 20x); "
                "errors: init %.2f, fast %.2f, powell %.2f deg\n",
                f.final.sil, f.final.total, f.seconds, w.curve.back().iteration, w.evaluations, w.final.sil, w.final.total,
                w.seconds, f.final.sil <= w.final.sil ? "<=" : ">", w.seconds / f.seconds, w.seconds / reach, reach,
                mean_abs_rotation_error(s, init, c.truth), mean_abs_rotation_error(s, f.poses, c.truth),
                mean_abs_rotation_error(s, w.poses, c.truth));
  }
}
BENCHMARK(BM_TrackFastVsPowell)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

// bench/CMakeLists.txt links benchmark::benchmark (not benchmark_main): one file must give main.
BENCHMARK_MAIN();
