// Motion amplitudes per joint group: parsing, each group moving by its amplitude on every body,
// and elbows that really bend (their freedoms swing the forearm, whatever the rig names them).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/synth/motion.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "tests/synth/synth_support.hpp"

using namespace tt;

namespace {

/// The forearm's direction in its upper arm's frame (the elbow's bend, whatever its freedoms).
Eigen::Vector3d forearm_in_upper_arm(const body::Skeleton& sk, const Eigen::VectorXd& th, int radius) {
  const auto M = body::forward_kinematics(sk, th);
  const int humerus = sk.bones[radius].parent;
  const Eigen::Vector3d d = M[radius].topLeftCorner<3, 3>() * sk.bones[radius].tip;
  return (M[humerus].topLeftCorner<3, 3>().transpose() * d).normalized();
}

}  // namespace

TEST(SynthAmplitude, ParsesGroupsOverridesASubsetAndRejectsBadParts) {
  const synth::MotionAmplitude w = synth::default_amplitude(synth::MotionKind::kWobble);
  EXPECT_EQ(w, (synth::MotionAmplitude{4, 8, 10, 10, 10}));
  EXPECT_EQ(synth::default_amplitude(synth::MotionKind::kPlaid), (synth::MotionAmplitude{8, 16, 20, 20, 20}));
  const auto a = synth::parse_amplitude("back=6,neck=12,clavicle=15,shoulder=15,elbow=15", w);
  EXPECT_EQ(a, (synth::MotionAmplitude{6, 12, 15, 15, 15}));
  const auto b = synth::parse_amplitude("elbow=20", w);
  EXPECT_EQ(b, (synth::MotionAmplitude{4, 8, 10, 10, 20}));
  for (const char* bad : {"elbow=abc", "knee=5", "elbow", "elbow=5,", "elbow=-1", "elbow=120", "elbow=5x", ""})
    EXPECT_THROW(synth::parse_amplitude(bad, w), InputError) << bad;
}

TEST(SynthAmplitude, EachGroupMovesByTheAskedAmplitudeAndElbowsReallyBend) {
  synth::MotionSpec spec;
  spec.amplitude = synth::parse_amplitude("back=6,neck=12,clavicle=15,shoulder=15,elbow=15",
                                          synth::default_amplitude(synth::MotionKind::kWobble));
  for (const synth::Subject& s : test::subjects_at_hand()) {
    const auto& sk = s.model.skeleton;
    const auto roles = synth::bone_roles(sk);
    const auto poses = synth::make_motion(s, spec, 30, 4);
    int elbows = 0;
    for (int b = 0; b < sk.bone_count(); ++b) {
      const double amp = synth::amplitude_deg(*spec.amplitude, roles[b].role);
      double peak = 0;  // the largest change of any rotational freedom of the bone
      for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
        const int i = sk.dof_offset(b) + static_cast<int>(k);
        for (const auto& th : poses) peak = std::max(peak, std::abs(th[i] - s.base_pose[i]));
      }
      EXPECT_LE(peak, amp + 1e-9) << s.name << " " << sk.bones[b].name;
      if (amp > 0 && !sk.bones[b].dofs.empty()) {
        EXPECT_GT(peak, 0.6 * amp) << s.name << " " << sk.bones[b].name;
      }
      if (roles[b].role != synth::BoneRole::kRadius || roles[b].side == 0) continue;
      // The forearm swings in its upper arm's frame: the elbow bends, not only twists.
      const Eigen::Vector3d d0 = forearm_in_upper_arm(sk, s.base_pose, b);
      double bend = 0;
      for (const auto& th : poses)
        bend = std::max(bend, std::acos(std::clamp(d0.dot(forearm_in_upper_arm(sk, th, b)), -1.0, 1.0)) * 180 / M_PI);
      std::printf("%s %s: peak freedom change %.1f deg, forearm swing %.1f deg (asked %.0f)\n", s.name.c_str(),
                  sk.bones[b].name.c_str(), peak, bend, amp);
      EXPECT_GT(bend, 0.5 * amp) << s.name << " " << sk.bones[b].name;
      ++elbows;
    }
    EXPECT_EQ(elbows, 2) << s.name << ": both elbows found by role";
  }
}

TEST(SynthAmplitude, ZeroAmplitudeHoldsAGroupStill) {
  synth::MotionSpec spec;
  spec.amplitude = synth::parse_amplitude("elbow=0,shoulder=0", synth::default_amplitude(synth::MotionKind::kWobble));
  const synth::Subject& s = synth::mannequin();
  const auto& sk = s.model.skeleton;
  const auto roles = synth::bone_roles(sk);
  const auto poses = synth::make_motion(s, spec, 10, 2);
  double arm = 0, back = 0;
  for (const auto& th : poses)
    for (int b = 0; b < sk.bone_count(); ++b)
      for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
        const int i = sk.dof_offset(b) + static_cast<int>(k);
        const double d = std::abs(th[i] - s.base_pose[i]);
        if (roles[b].role == synth::BoneRole::kRadius || roles[b].role == synth::BoneRole::kHumerus) arm = std::max(arm, d);
        if (roles[b].role == synth::BoneRole::kBack) back = std::max(back, d);
      }
  EXPECT_EQ(arm, 0.0);
  EXPECT_GT(back, 1.0);
}
