// The skeleton fit on the realistic bodies in their A-pose: its shoulder joints against each
// rig's own. Their heads differ (CesiumMan's is a fifth of its height): shoulders at Winter's
// 0.818 H put CesiumMan's upper arms in its head, so its shoulders are placed from its measured
// chin. MakeHuman's chin lies within adults' spread of Winter's, and it keeps his heights.
// With the arms hanging down, CesiumMan's right arm touches its trunk at the abdomen's height,
// which once moved the midline onto the right leg (no leg found: the fit threw).
#include <cstdio>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

// arm_down_deg: the upper arms' angle below horizontal (45: the subject's own A-pose).
void expect_shoulders_on_the_rig(synth::SubjectKind kind, double within_m, double arm_down_deg = 45) {
  const synth::Subject s = synth::load_subject(kind, test::shared_data());
  synth::BasePoseOptions bp;
  bp.arm_down_deg = arm_down_deg;
  bp.exact_arms = true;
  const Eigen::VectorXd pose = arm_down_deg == 45 ? s.base_pose : synth::base_pose(s.model.skeleton, bp);
  const body::FitResult fit = body::fit_skeleton(body::default_skeleton(), body::pose_mesh(s.model, pose));
  const auto ours = body::joint_positions(fit.skeleton, body::forward_kinematics(fit.skeleton, fit.theta));
  const auto theirs = body::joint_positions(s.model.skeleton, body::forward_kinematics(s.model.skeleton, pose));
  for (int side = 0; side < 2; ++side) {
    const int b = fit.skeleton.bone_index(side == 0 ? "humerus_l" : "humerus_r");
    const int r = synth::find_bone(s.model.skeleton, synth::BoneRole::kHumerus, side == 0 ? +1 : -1);
    ASSERT_GE(b, 0);
    ASSERT_GE(r, 0) << s.name << ": no upper arm in the rig";
    const Eigen::Vector3d d = ours[static_cast<size_t>(b)] - theirs[static_cast<size_t>(r)];
    std::printf("%s, arms %.0f deg down, %s shoulder: %.1f cm off (height %.1f cm)\n", s.name.c_str(), arm_down_deg,
                side == 0 ? "left" : "right", 100 * d.norm(), 100 * d.z());
    EXPECT_LT(d.norm(), within_m) << s.name << " side " << side;
  }
}

}  // namespace

TEST(ShoulderFit, MakeHumanShouldersLieOnItsRigs) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  expect_shoulders_on_the_rig(synth::SubjectKind::kMakeHuman, 0.07);  // 5.4 / 6.1 cm
}

TEST(ShoulderFit, CesiumManShouldersLieOnItsRigsBelowItsLargeHead) {
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  // At Winter's 0.818 H they were 17.6 / 18.4 cm off; placed from the chin 4.2 / 4.7 cm.
  expect_shoulders_on_the_rig(synth::SubjectKind::kCesiumMan, 0.06);
}

TEST(ShoulderFit, ArmsHangingDownKeepTheShouldersOnTheRigs) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  expect_shoulders_on_the_rig(synth::SubjectKind::kMakeHuman, 0.07, 75);  // 5.4 / 6.2 cm
  expect_shoulders_on_the_rig(synth::SubjectKind::kCesiumMan, 0.06, 75);  // 2.9 / 5.1 cm
}
