// Arm poses: the upper arms come out at the asked angle on every body, and the capture stands in it.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/synth/pose_tools.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

constexpr synth::ArmPose kArmPoses[] = {synth::ArmPose::kDown, synth::ArmPose::kA, synth::ArmPose::kOut};

}  // namespace

TEST(SynthArms, TheArmAngleComesOutAsAskedOnEveryBody) {
  for (const synth::Subject& s : test::subjects_at_hand()) {
    const auto& sk = s.model.skeleton;
    for (synth::ArmPose a : kArmPoses) {
      // As generate() does: the subject's own A-pose, else the arms aimed exactly.
      synth::BasePoseOptions bp;
      bp.arm_down_deg = synth::arm_down_deg(a);
      bp.exact_arms = true;
      const Eigen::VectorXd th = a == synth::ArmPose::kA ? s.base_pose : synth::base_pose(sk, bp);
      for (int side : {1, -1}) {
        const double got = synth::arm_down_angle_deg(sk, th, side);
        std::printf("%s arms %s side %+d: %.2f deg below horizontal (asked %.0f)\n", s.name.c_str(),
                    synth::arms_name(a).c_str(), side, got, bp.arm_down_deg);
        if (a == synth::ArmPose::kA) {  // rest poses already a little lower (MakeHuman's 50°) are kept
          EXPECT_GT(got, 43.0) << s.name << " side " << side;
          EXPECT_LT(got, 55.0) << s.name << " side " << side;
        } else {
          EXPECT_NEAR(got, bp.arm_down_deg, 2.0) << s.name << " arms " << synth::arms_name(a) << " side " << side;
        }
      }
    }
    EXPECT_TRUE(synth::base_pose(sk).isApprox(s.base_pose, 1e-12)) << s.name;
  }
  EXPECT_EQ(synth::arm_down_deg(synth::ArmPose::kA), 45.0);
  EXPECT_EQ(synth::parse_arms("down"), synth::ArmPose::kDown);
  EXPECT_EQ(synth::arms_name(synth::parse_arms("out")), "out");
  EXPECT_THROW(synth::parse_arms("sideways"), InputError);
}

TEST(SynthArms, TheCaptureStandsInTheAskedPose) {
  test::TempDir dir;
  auto o = test::small_options(1, 96, 72, synth::MotionKind::kStill);
  o.arms = synth::ArmPose::kDown;
  synth::generate(o, test::test_subject(), dir / "d", JobContext{});
  const auto ja = read_json(dir / "d" / "ground_truth" / "joint_angles.json");
  const auto& sk = test::test_subject().model.skeleton;
  const Eigen::VectorXd base = body::pose_from_json(sk, ja["base_pose"], "joint_angles.json");
  const Eigen::VectorXd t0 = body::pose_from_json(sk, ja["frames"][0]["pose"], "joint_angles.json");
  for (int side : {1, -1}) {
    EXPECT_NEAR(synth::arm_down_angle_deg(sk, base, side), 75.0, 3.0);
    EXPECT_NEAR(synth::arm_down_angle_deg(sk, t0, side), 75.0, 3.0);
  }
  const auto cj = read_json(dir / "d" / "capture.json");
  EXPECT_EQ(cj["generator"]["arms"], "down");
  EXPECT_EQ(cj["generator"]["arm_down_deg"], 75.0);
}
