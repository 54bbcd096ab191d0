// Evaluation metrics that need no capture: the joint localisation error between two skeletons.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/pipeline/evaluate.hpp"

namespace {

using tt::body::Skeleton;

std::vector<Eigen::VectorXd> swing(const Skeleton& s, const std::string& dof, int frames, double amp_deg) {
  const auto names = s.dof_names();
  const auto it = std::find(names.begin(), names.end(), dof);
  EXPECT_NE(it, names.end()) << dof;
  const auto k = static_cast<int>(it - names.begin());
  std::vector<Eigen::VectorXd> out(static_cast<size_t>(frames), s.zero_pose());
  for (int t = 0; t < frames; ++t) out[static_cast<size_t>(t)][k] = amp_deg * std::sin(2.0 * M_PI * t / frames);
  return out;
}

TEST(JointPositionError, ZeroForTheSameMotionAndOnlyAnOffsetForAShiftedSkeleton) {
  const Skeleton s = tt::body::default_skeleton();
  const auto poses = swing(s, "humerus_l.rx", 12, 20.0);
  const auto same = tt::pipeline::joint_position_error(s, poses, s, poses);
  ASSERT_TRUE(same);
  EXPECT_NEAR(same->mean_mm, 0.0, 1e-9);
  EXPECT_NEAR(same->motion_mm, 0.0, 1e-9);
  EXPECT_EQ(same->motion_per_frame_mm.size(), 12u);
  EXPECT_EQ(same->motion_per_bone_mm.size(), static_cast<size_t>(s.bone_count()));

  // The whole skeleton 3 cm to the side: every tip 30 mm off, but the motion is the same.
  Skeleton shifted = s;
  shifted.bones[0].rest_offset(0, 3) += 0.03;
  const auto off = tt::pipeline::joint_position_error(shifted, poses, s, poses);
  ASSERT_TRUE(off);
  EXPECT_NEAR(off->mean_mm, 30.0, 1e-6);
  EXPECT_NEAR(off->motion_mm, 0.0, 1e-6);
}

TEST(JointPositionError, AMissedSwingShowsInTheMovingBonesOnly) {
  const Skeleton s = tt::body::default_skeleton();
  const auto truth = swing(s, "humerus_l.rx", 12, 20.0);
  const std::vector<Eigen::VectorXd> still(12, s.zero_pose());
  const auto e = tt::pipeline::joint_position_error(s, still, s, truth);
  ASSERT_TRUE(e);
  EXPECT_GT(e->motion_mm, 0.0);
  double humerus = -1, radius = -1, femur = -1;
  for (const auto& [name, mm] : e->motion_per_bone_mm) {
    if (name == "humerus_l") humerus = mm;
    if (name == "radius_l") radius = mm;
    if (name == "femur_l") femur = mm;
  }
  // The elbow (humerus tip) swings on a ~0.3 m arm by +-20 degrees: tens of millimetres; the
  // wrist further out moves more; the leg not at all.
  EXPECT_GT(humerus, 30.0);
  EXPECT_GT(radius, humerus);
  EXPECT_NEAR(femur, 0.0, 1e-9);
  // Frames 0 and 6 are at the swing's zero crossings, frame 3 at its peak.
  EXPECT_GT(e->motion_per_frame_mm[3], e->motion_per_frame_mm[0]);
  // Skeletons with no bone in common: no figure.
  Skeleton other = s;
  for (auto& b : other.bones) b.name += "_x";
  EXPECT_FALSE(tt::pipeline::joint_position_error(other, still, s, truth));
}

}  // namespace

namespace {

/// Points along a bone of the skeleton posed at θ (joint to tip, a little off the axis).
std::vector<tt::geometry::Vec3f> along_bone(const Skeleton& s, const Eigen::VectorXd& theta, const std::string& bone) {
  const auto M = tt::body::forward_kinematics(s, theta);
  const int b = s.bone_index(bone);
  EXPECT_GE(b, 0) << bone;
  std::vector<tt::geometry::Vec3f> out;
  for (double u : {0.3, 0.5, 0.7}) {
    const Eigen::Vector3d p = (M[static_cast<size_t>(b)] * (u * s.bones[static_cast<size_t>(b)].tip).homogeneous()).head<3>();
    out.push_back((p + Eigen::Vector3d(0, 0, 0.005)).cast<float>());
  }
  return out;
}

}  // namespace

TEST(GroundTruthParts, PointsTakeThePartOfTheirNearestBone) {
  using tt::pipeline::BodyPart;
  // The default skeleton with a hand bone beyond the left wrist (its forearm is a leaf).
  Skeleton s = tt::body::default_skeleton();
  const int radius = s.bone_index("radius_l");
  tt::body::Bone hand{"hand_l", radius, Eigen::Matrix4d::Identity(), {}, 0.35 * s.bones[static_cast<size_t>(radius)].tip};
  hand.rest_offset.topRightCorner<3, 1>() = s.bones[static_cast<size_t>(radius)].tip;
  s.bones.push_back(hand);
  const Eigen::VectorXd theta = s.zero_pose();
  const std::vector<std::pair<std::string, BodyPart>> expect = {
      {"hand_l", BodyPart::kHands},    {"radius_r", BodyPart::kForearms}, {"humerus_l", BodyPart::kUpperArms},
      {"head", BodyPart::kHead},       {"thorax", BodyPart::kTrunk},      {"tibia_r", BodyPart::kLegs}};
  for (const auto& [bone, part] : expect) {
    const auto labels = tt::pipeline::label_body_parts(along_bone(s, theta, bone), s, theta);
    for (BodyPart p : labels) EXPECT_EQ(tt::pipeline::body_part_name(p), std::string(tt::pipeline::body_part_name(part))) << bone;
  }
}
