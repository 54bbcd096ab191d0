// Mirror (issue 24, item 2): one side of a posed skeleton onto the other, exactly, about the
// body's own sagittal plane, leaving the bones between the sides alone.
#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/joint_handles.hpp"
#include "core/body/mirror.hpp"

using namespace tt::body;

namespace {

void set(const Skeleton& s, Eigen::VectorXd& th, const std::string& bone, const std::string& dof, double v) {
  const int i = dof_index(s, bone, dof);
  ASSERT_GE(i, 0) << bone << "." << dof;
  th[i] = v;
}

// Turned, leaning and bent, each limb somewhere else, every angle within its limits.
Eigen::VectorXd odd_pose(const Skeleton& s) {
  Eigen::VectorXd th = a_pose(s);
  set(s, th, "root", "tx", 0.03);
  set(s, th, "root", "ty", -0.05);
  set(s, th, "root", "rz", 37);
  set(s, th, "root", "ry", 4);
  set(s, th, "root", "rx", -3);
  set(s, th, "back", "rz", 6);
  set(s, th, "back", "ry", -5);
  set(s, th, "back", "rx", 9);
  set(s, th, "thorax", "ry", 4);
  set(s, th, "neck", "rx", 10);
  set(s, th, "clavicle_l", "rz", 12);
  set(s, th, "clavicle_l", "ry", -8);
  set(s, th, "humerus_l", "rz", -35);
  set(s, th, "humerus_l", "rx", 25);
  set(s, th, "radius_l", "rx", 70);
  set(s, th, "femur_l", "rz", 15);
  set(s, th, "femur_l", "rx", -25);
  set(s, th, "tibia_l", "rx", 40);
  set(s, th, "humerus_r", "rz", 50);
  set(s, th, "radius_r", "rx", 10);
  set(s, th, "femur_r", "rx", -5);
  return th;
}

void expect_mirrored(const Skeleton& s0, const Eigen::VectorXd& th0, const MirrorResult& r, bool left_to_right, double tol_m) {
  const auto M0 = forward_kinematics(s0, th0);
  const auto M = forward_kinematics(r.skeleton, r.theta);
  const auto J0 = joint_positions(s0, M0), J = joint_positions(r.skeleton, M);
  const auto T0 = tip_positions(s0, M0), T = tip_positions(r.skeleton, M);
  std::vector<int> role(s0.bones.size(), 0);  // 1 source, 2 destination
  for (auto [a, b] : side_pairs(s0, left_to_right)) {
    role[static_cast<size_t>(a)] = 1;
    role[static_cast<size_t>(b)] = 2;
    EXPECT_LT((J[static_cast<size_t>(b)] - r.plane.reflect(J0[static_cast<size_t>(a)])).norm(), tol_m) << s0.bones[static_cast<size_t>(b)].name;
    EXPECT_LT((T[static_cast<size_t>(b)] - r.plane.reflect(T0[static_cast<size_t>(a)])).norm(), tol_m) << s0.bones[static_cast<size_t>(b)].name;
  }
  for (size_t b = 0; b < role.size(); ++b) {
    if (role[b] == 2) continue;  // the source side and the middle stay exactly
    EXPECT_EQ(J[b], J0[b]) << s0.bones[b].name;
    EXPECT_EQ(T[b], T0[b]) << s0.bones[b].name;
  }
}

}  // namespace

TEST(Mirror, SagittalPlaneGoesThroughThePelvisAndTurnsWithIt) {
  const Skeleton s = default_skeleton();
  const Eigen::VectorXd th = odd_pose(s);
  const SagittalPlane p = sagittal_plane(s, th);
  const auto M = forward_kinematics(s, th);
  const auto hs = joint_handles(s);
  const Eigen::Vector3d pelvis = handle_position(s, M, hs[static_cast<size_t>(find_handle(s, hs, "pelvis"))]);
  EXPECT_LT((p.reflect(pelvis) - pelvis).norm(), 1e-12);
  // Its normal is the pelvis's left: +x of the root frame, turned 37° about z and leaning.
  const Eigen::Vector3d root_x = M[0].topLeftCorner<3, 3>().col(0);
  EXPECT_LT((p.normal - root_x).norm(), 1e-12);
  const Eigen::Matrix3d R = p.reflection().topLeftCorner<3, 3>();
  EXPECT_NEAR(R.determinant(), -1.0, 1e-12);
  EXPECT_LT((p.reflection() * Eigen::Vector4d(0.3, -0.2, 1.1, 1) - p.reflect({0.3, -0.2, 1.1}).homogeneous()).norm(), 1e-12);
}

TEST(Mirror, LeftOntoRightIsExactAndLeavesTheMiddleAlone) {
  const Skeleton s = default_skeleton();
  const Eigen::VectorXd th = odd_pose(s);
  const MirrorResult r = mirror_side(s, th, true);
  EXPECT_TRUE(r.skipped.empty());
  EXPECT_TRUE(r.clamped.empty()) << r.clamped.front();
  expect_mirrored(s, th, r, true, 1e-9);
  // The spine bent sideways puts the clavicles' common joint off the plane: said so.
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_EQ(r.notes[0].rfind("clavicle_r now starts", 0), 0u) << r.notes[0];
  // The angles map as the pair's frames do (local x flipped): rx stays, ry and rz change sign.
  EXPECT_NEAR(r.theta[dof_index(s, "humerus_r", "rz")], 35, 1e-9);
  EXPECT_NEAR(r.theta[dof_index(s, "humerus_r", "rx")], 25, 1e-9);
  EXPECT_NEAR(r.theta[dof_index(s, "clavicle_r", "rz")], -12, 1e-9);
  EXPECT_NEAR(r.theta[dof_index(s, "radius_r", "rx")], 70, 1e-9);
  // The same plane again: mirroring twice changes nothing; right onto left restores symmetry too.
  const MirrorResult twice = mirror_side(r.skeleton, r.theta, true);
  const auto J1 = joint_positions(r.skeleton, forward_kinematics(r.skeleton, r.theta));
  const auto J2 = joint_positions(twice.skeleton, forward_kinematics(twice.skeleton, twice.theta));
  for (size_t b = 0; b < J1.size(); ++b) EXPECT_LT((J1[b] - J2[b]).norm(), 1e-9) << s.bones[b].name;
  const MirrorResult back = mirror_side(r.skeleton, r.theta, false);
  expect_mirrored(r.skeleton, r.theta, back, false, 1e-9);
}

TEST(Mirror, RightOntoLeftAfterAnEditAndAnglesBeyondTheOtherSidesLimits) {
  Skeleton s = default_skeleton();
  Eigen::VectorXd th = odd_pose(s);
  // An edited right arm (longer forearm) and an angle the left humerus cannot take mirrored.
  s.bones[static_cast<size_t>(s.bone_index("radius_r"))].tip *= 1.1;
  set(s, th, "humerus_r", "rx", -80);  // right [-90, 60]; mirrored: left rx -80, outside [-60, 90]
  const MirrorResult r = mirror_side(s, th, false);
  ASSERT_EQ(r.clamped.size(), 1u);
  EXPECT_EQ(r.clamped[0], "humerus_l.rx -80.0 -> -60.0");
  set(s, th, "humerus_r", "rx", -40);
  // The pelvis upright: the mirrored foot is on the floor as the other one is.
  set(s, th, "root", "ry", 0);
  set(s, th, "root", "rx", 0);
  const MirrorResult ok = mirror_side(s, th, false);
  EXPECT_TRUE(ok.clamped.empty());
  expect_mirrored(s, th, ok, false, 1e-9);
  const auto T = tip_positions(ok.skeleton, forward_kinematics(ok.skeleton, ok.theta));
  EXPECT_NEAR(T[static_cast<size_t>(s.bone_index("foot_l"))].z(), T[static_cast<size_t>(s.bone_index("foot_r"))].z(), 1e-12);
  const auto& sk = ok.skeleton;
  EXPECT_NEAR(sk.bones[static_cast<size_t>(sk.bone_index("radius_l"))].tip.norm(),
              sk.bones[static_cast<size_t>(sk.bone_index("radius_r"))].tip.norm(), 1e-12);
}
