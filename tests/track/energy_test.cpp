// The energy of Eq. 3 on the capsule figure: E_sil zero at the true poses, per-frame rendering,
// units of E_kin and E_smooth, joint limits, GL and CPU back ends giving the same energy.
#include <gtest/gtest.h>

#include "core/track/capsule_figure.hpp"
#include "core/track/track_problem.hpp"
#include "core/util/error.hpp"

using namespace tt;
using namespace tt::track;

namespace {
struct Fixture {
  body::SkinnedModel fig = capsule_figure(0.04);
  TrackInput rig = capsule_rig(3, 240, 180, 20.0, true);
  std::vector<Eigen::VectorXd> truth = wobble_poses(fig.skeleton, 3, 5.0);
  Fixture() { render_masks(fig, truth, rig); }
};
const Fixture& fx() {
  static const Fixture f;
  return f;
}
int dof(const body::Skeleton& s, const std::string& name) {
  const auto n = s.dof_names();
  return static_cast<int>(std::find(n.begin(), n.end(), name) - n.begin());
}
}  // namespace

TEST(Energy, SilhouetteTermIsZeroAtTheTruthAndGrowsAway) {
  const auto& f = fx();
  const TrackProblem p(f.fig, f.rig, {});
  const EnergyTerms e = p.energy(f.truth);
  EXPECT_EQ(e.sil, 0.0);
  auto off = f.truth;
  off[1][dof(f.fig.skeleton, "humerus_l.rz")] += 10;
  const double s1 = p.sil_energy(1, off[1]);
  EXPECT_GT(s1, 1e-4);
  // Eq. 4: XOR pixels / (w h), summed over the frame's two views.
  const cv::Mat m0 = p.model_mask(1, 0, off[1]), m1 = p.model_mask(1, 1, off[1]);
  cv::Mat x0, x1;
  cv::bitwise_xor(m0, f.rig.masks[1][0], x0);
  cv::bitwise_xor(m1, f.rig.masks[1][1], x1);
  EXPECT_NEAR(s1, (cv::countNonZero(x0) + cv::countNonZero(x1)) / (240.0 * 180.0), 1e-12);
}

TEST(Energy, ChangingOneFrameRendersOnlyThatFrame) {
  const auto& f = fx();
  const TrackProblem p(f.fig, f.rig, {});
  const long before = p.frame_renders();
  p.sil_energy(2, f.truth[2]);
  EXPECT_EQ(p.frame_renders() - before, 1);
  p.energy(f.truth);
  EXPECT_EQ(p.frame_renders() - before, 1 + 3);
}

TEST(Energy, PriorUnitsAreRadiansAndMetres) {
  const auto& f = fx();
  const auto& s = f.fig.skeleton;
  const TrackProblem p(f.fig, f.rig, {});
  std::vector<Eigen::VectorXd> poses(3, f.truth[0]);
  EXPECT_EQ(p.energy(poses).smooth, 0.0);
  EXPECT_EQ(p.energy(poses).kin, 0.0);
  // A 1° step of one rotation in frame 2: E_smooth = 2 (π/180)^2 (steps 1->2 only... and none else).
  poses[2][dof(s, "humerus_l.rx")] += 1.0;
  const EnergyTerms e = p.energy(poses);
  EXPECT_NEAR(e.smooth, std::pow(M_PI / 180, 2), 1e-15);
  EXPECT_EQ(e.kin, 0.0);  // the arm does not move the feet
  // 1 cm of root translation in frame 1: every foot point moves 1 cm, E_kin = n * 1e-4 m^2,
  // and E_smooth gets (0.01 m)^2 twice (steps 0->1 and 1->2).
  poses = std::vector<Eigen::VectorXd>(3, f.truth[0]);
  poses[1][dof(s, "root.tx")] += 0.01;
  const EnergyTerms k = p.energy(poses);
  ASSERT_EQ(p.foot_bones().size(), 2u);
  EXPECT_NEAR(k.kin, 4 * 1e-4, 1e-12);
  EXPECT_NEAR(k.smooth, 2 * 1e-4, 1e-12);
  EXPECT_NEAR(k.total, k.sil + 0.4 * k.kin + 0.25 * k.smooth, 1e-15);
  // kin_unit_m = 0.01: the same drift in centimetres.
  EnergyWeights cm;
  cm.kin_unit_m = 0.01;
  const TrackProblem pc(f.fig, f.rig, cm);
  EXPECT_NEAR(pc.energy(poses).kin, 4.0, 1e-8);
}

TEST(Energy, JointLimitsAreEnforcedByProjection) {
  const auto& f = fx();
  const auto& s = f.fig.skeleton;
  const TrackProblem p(f.fig, f.rig, {});
  Eigen::VectorXd th = f.truth[0];
  const int elbow = dof(s, "radius_l.rx");
  th[elbow] = -40;  // below the 0.01° limit
  EXPECT_DOUBLE_EQ(p.clamp(th)[elbow], 0.01);
  Eigen::VectorXd at = th;
  at[elbow] = 0.01;
  EXPECT_EQ(p.sil_energy(0, th), p.sil_energy(0, at));
}

TEST(Energy, FeetAreTheBonesNamedFoot) {
  const auto& s = fx().fig.skeleton;
  const auto feet = find_foot_bones(s);
  ASSERT_EQ(feet.size(), 2u);
  EXPECT_EQ(s.bones[feet[0]].name.substr(0, 4), "foot");
  EXPECT_EQ(s.bones[feet[1]].name.substr(0, 4), "foot");
}

TEST(Energy, GlAndCpuBackEndsGiveTheSameEnergy) {
  const auto& f = fx();
  std::unique_ptr<TrackProblem> gl;
  try {
    gl = std::make_unique<TrackProblem>(f.fig, f.rig, EnergyWeights{}, RenderBackend::kGl);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "no GL: " << e.what();
  }
  const TrackProblem cpu(f.fig, f.rig, {});
  auto off = f.truth;
  for (auto& th : off) th[dof(f.fig.skeleton, "back.rx")] += 6;
  const double a = cpu.energy(off).sil, b = gl->energy(off).sil;
  EXPECT_GT(a, 1e-3);
  EXPECT_NEAR(a, b, 0.01 * a);
}

TEST(Energy, BadInputNamesFrameAndCamera) {
  const auto& f = fx();
  TrackInput bad = f.rig;
  bad.masks[1][1] = cv::Mat::zeros(10, 10, CV_8UC1);
  try {
    TrackProblem p(f.fig, bad, {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1 camera high"), std::string::npos) << e.what();
  }
  bad = f.rig;
  bad.masks.pop_back();
  EXPECT_THROW(TrackProblem(f.fig, bad, {}), InputError);
}
