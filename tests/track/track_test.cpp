// Tracking on the capsule figure (small frames and images so that the folder runs in seconds):
// the fast optimiser recovers a wobble, beats Powell from noisy poses, does not depend on the
// thread count, honours the stop token within 0.2 s and reports progress.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "core/track/capsule_figure.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

using namespace tt;
using namespace tt::track;

namespace {
struct Scene {
  body::SkinnedModel fig;
  TrackInput rig;
  std::vector<Eigen::VectorXd> truth;
};
Scene scene(int frames, int w, int h, double amp, double period, double voxel) {
  Scene s;
  s.fig = capsule_figure(voxel);
  s.rig = capsule_rig(frames, w, h, 12.0, true);
  s.truth = wobble_poses(s.fig.skeleton, frames, amp, period);
  render_masks(s.fig, s.truth, s.rig);
  return s;
}
double mean_abs_deg(const body::Skeleton& s, const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b,
                    const std::vector<std::string>& bones = {}) {
  double sum = 0;
  int n = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    int i = 0;
    for (const auto& bone : s.bones)
      for (const auto& d : bone.dofs) {
        const bool use = bones.empty() || std::find(bones.begin(), bones.end(), bone.name) != bones.end();
        if (use && d.type == body::DofType::kRotation) {
          sum += std::abs(a[t][i] - b[t][i]);
          ++n;
        }
        ++i;
      }
  }
  return sum / n;
}
std::vector<Eigen::VectorXd> noisy(const body::Skeleton& s, std::vector<Eigen::VectorXd> p, double sigma, int seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto& th : p)
    for (const char* b : {"back", "thorax", "humerus_l", "humerus_r", "radius_l", "radius_r"}) {
      const int bi = s.bone_index(b);
      for (size_t j = 0; j < s.bones[bi].dofs.size(); ++j) th[s.dof_offset(bi) + j] += noise(rng);
    }
  return p;
}
const std::vector<std::string> kArms = {"humerus_l", "humerus_r", "radius_l", "radius_r"};
}  // namespace

TEST(Track, FastRecoversAWobbleFromNoisyPoses) {
  const Scene sc = scene(4, 320, 240, 6.0, 30.0, 0.03);
  const auto init = noisy(sc.fig.skeleton, sc.truth, 6.0, 11);
  std::vector<ProgressInfo> progress;
  JobContext ctx;
  ctx.on_progress = [&](const ProgressInfo& p) { progress.push_back(p); };
  const TrackResult r = track::track(sc.fig, sc.rig, init, TrackOptions{}, ctx);
  const double e0 = mean_abs_deg(sc.fig.skeleton, init, sc.truth, kArms);
  const double e1 = mean_abs_deg(sc.fig.skeleton, r.poses, sc.truth, kArms);
  std::printf("fast, 4 frames 320x240, truth + 6 deg noise: E_sil %.5f -> %.5f, E %.5f -> %.5f, arm error %.2f -> %.2f deg (all %.2f), %.2f s\n",
              r.initial.sil, r.final.sil, r.initial.total, r.final.total, e0, e1,
              mean_abs_deg(sc.fig.skeleton, r.poses, sc.truth), r.seconds);
  for (const auto& c : r.curve) std::printf("  it %d f%d sil %.5f total %.5f\n", c.iteration, c.level_factor, c.energy.sil, c.energy.total);
  EXPECT_EQ(r.optimizer, "fast");
  EXPECT_LT(r.final.sil, 0.2 * r.initial.sil);
  EXPECT_LT(r.final.total, r.initial.total);
  // Over 4 frames (36° of turntable) one arm hides behind the body in the side view and swings
  // along the front camera's axis: part of the arm error is not observable here.
  EXPECT_LT(e1, 0.5 * e0);
  EXPECT_LT(e1, 2.5);
  // Energy curve: starts at the initial energy, full-resolution entries never rise above it.
  ASSERT_GE(r.curve.size(), 3u);
  EXPECT_EQ(r.curve.front().iteration, 0);
  EXPECT_DOUBLE_EQ(r.curve.front().energy.total, r.initial.total);
  EXPECT_EQ(r.curve.back().level_factor, 1);
  // Feet stay put: every foot point within 1 cm of its true position.
  const TrackProblem p(sc.fig, sc.rig, {});
  for (int t = 0; t < 4; ++t) {
    const auto a = p.foot_points(r.poses[t]), b = p.foot_points(sc.truth[t]);
    for (size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 0.01) << "frame " << t;
  }
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().phase, "track");
  EXPECT_DOUBLE_EQ(progress.back().fraction, 1.0);
  bool has_energy = false;
  for (const auto& m : progress) has_energy |= m.message.find("E=") != std::string::npos;
  EXPECT_TRUE(has_energy);
}

TEST(Track, FastReachesALowerEnergyThanPowellSooner) {
  const Scene sc = scene(2, 240, 180, 4.0, 30.0, 0.04);
  const auto init = noisy(sc.fig.skeleton, sc.truth, 10.0, 5);
  TrackOptions fo, po;
  po.optimizer = Optimizer::kPowell;
  po.powell.max_iterations = 2;
  const TrackResult f = track::track(sc.fig, sc.rig, init, fo);
  const TrackResult w = track::track(sc.fig, sc.rig, init, po);
  std::printf("from truth + 10 deg: fast E_sil %.5f in %.2f s (%ld frame renders); powell E_sil %.5f in %.2f s (%ld)\n",
              f.final.sil, f.seconds, f.evaluations, w.final.sil, w.seconds, w.evaluations);
  EXPECT_LT(w.final.total, w.initial.total);
  for (size_t i = 1; i < w.curve.size(); ++i) EXPECT_LE(w.curve[i].energy.total, w.curve[i - 1].energy.total + 1e-12);
  EXPECT_LE(f.final.sil, w.final.sil);
  EXPECT_LT(f.evaluations, w.evaluations);
}

TEST(Track, ResultsDoNotDependOnTheThreadCount) {
  const Scene sc = scene(3, 200, 150, 5.0, 12.0, 0.05);
  const auto init = noisy(sc.fig.skeleton, sc.truth, 5.0, 3);
  for (auto opt : {Optimizer::kFast, Optimizer::kPowell}) {
    TrackOptions o;
    o.optimizer = opt;
    o.powell.max_evaluations = 300;
    TrackResult a, b;
    {
      ThreadLimit one(1);
      a = track::track(sc.fig, sc.rig, init, o);
    }
    {
      ThreadLimit two(2);
      b = track::track(sc.fig, sc.rig, init, o);
    }
    ASSERT_EQ(a.poses.size(), b.poses.size());
    for (size_t t = 0; t < a.poses.size(); ++t) EXPECT_EQ(a.poses[t], b.poses[t]) << optimizer_name(opt) << " frame " << t;
    EXPECT_EQ(a.final.total, b.final.total);
    EXPECT_EQ(a.curve.size(), b.curve.size());
  }
}

TEST(Track, StopTokenIsHonouredWithinAFifthOfASecond) {
  const Scene sc = scene(6, 320, 240, 5.0, 12.0, 0.03);
  for (auto opt : {Optimizer::kFast, Optimizer::kPowell}) {
    TrackOptions o;
    o.optimizer = opt;
    std::stop_source src;
    JobContext ctx;
    ctx.stop = src.get_token();
    std::chrono::steady_clock::time_point asked;
    std::thread stopper([&] {
      // Well inside each run: the fast optimiser finishes this scene in about 0.1 s on a quick
      // host (a stop at 150 ms came after it had finished there).
      std::this_thread::sleep_for(std::chrono::milliseconds(opt == Optimizer::kFast ? 40 : 300));
      asked = std::chrono::steady_clock::now();
      src.request_stop();
    });
    bool cancelled = false;
    try {
      track::track(sc.fig, sc.rig, noisy(sc.fig.skeleton, sc.truth, 8.0, 1), o, ctx);
    } catch (const Cancelled&) {
      cancelled = true;
    }
    const auto done = std::chrono::steady_clock::now();
    stopper.join();
    ASSERT_TRUE(cancelled) << optimizer_name(opt) << " finished before the stop";
    const double late = std::chrono::duration<double>(done - asked).count();
    std::printf("%s: stopped %.3f s after the request\n", optimizer_name(opt).c_str(), late);
    EXPECT_LT(late, 0.2);
  }
}

TEST(Track, InputErrorsAndJson) {
  const Scene sc = scene(2, 160, 120, 3.0, 30.0, 0.06);
  EXPECT_THROW(track::track(sc.fig, sc.rig, {}, TrackOptions{}), InputError);
  EXPECT_THROW(track::track(sc.fig, sc.rig, {Eigen::VectorXd::Zero(3)}, TrackOptions{}), InputError);
  EXPECT_THROW(parse_optimizer("newton"), InputError);
  EXPECT_EQ(parse_optimizer("powell"), Optimizer::kPowell);
  TrackOptions o;
  o.fast.iterations = 2;
  const TrackResult r = track::track(sc.fig, sc.rig, {sc.truth[0]}, o);
  const nlohmann::json j = track_result_to_json(sc.fig.skeleton, r);
  EXPECT_EQ(j.at("optimizer"), "fast");
  EXPECT_EQ(j.at("curve").size(), r.curve.size());
  const auto back = poses_from_json(sc.fig.skeleton, j, "test");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_LT((back[1] - r.poses[1]).norm(), 1e-12);
}
