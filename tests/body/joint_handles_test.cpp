// Joint handles (issue 24, item 2): every joint of the default skeleton named as a joint, the
// wrists, toes and head top included, and IK that turns only the dragged limb.
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/joint_handles.hpp"
#include "core/body/skeleton_fit.hpp"

using namespace tt::body;

namespace {

const JointHandle& handle(const Skeleton& s, const std::vector<JointHandle>& hs, const std::string& name) {
  const int i = find_handle(s, hs, name);
  EXPECT_GE(i, 0) << name;
  return hs.at(static_cast<size_t>(std::max(i, 0)));
}

std::vector<std::string> names(const Skeleton& s, const std::vector<int>& bones) {
  std::vector<std::string> n;
  for (int b : bones) n.push_back(s.bones[static_cast<size_t>(b)].name);
  return n;
}

}  // namespace

TEST(JointHandles, DefaultSkeletonHasEveryJointNamedAsAJoint) {
  const Skeleton s = default_skeleton();
  const auto hs = joint_handles(s);
  std::set<std::string> got;
  for (const auto& h : hs) got.insert(h.name);
  const std::set<std::string> want = {"pelvis",  "spine",   "neck",    "head",    "head_top", "shoulder_l", "elbow_l",
                                      "wrist_l", "shoulder_r", "elbow_r", "wrist_r", "hip_l",  "knee_l",     "ankle_l",
                                      "toe_l",   "hip_r",   "knee_r",  "ankle_r", "toe_r"};
  EXPECT_EQ(got, want);
  EXPECT_EQ(hs.size(), want.size());  // no two handles on one point
  // The pelvis is the root's and the back's origin; the neck is where both clavicles start.
  EXPECT_EQ(names(s, handle(s, hs, "pelvis").origins), (std::vector<std::string>{"root", "back"}));
  EXPECT_EQ(names(s, handle(s, hs, "neck").origins), (std::vector<std::string>{"neck", "clavicle_l", "clavicle_r"}));
  // Bone names still find the handle at the bone's origin; the wrist is the forearm's tip.
  EXPECT_EQ(hs[static_cast<size_t>(find_handle(s, hs, "radius_r"))].name, "elbow_r");
  EXPECT_EQ(hs[static_cast<size_t>(find_handle(s, hs, "clavicle_l"))].name, "neck");
  const auto& w = handle(s, hs, "wrist_l");
  EXPECT_TRUE(w.tip);
  EXPECT_EQ(s.bones[static_cast<size_t>(w.bone)].name, "radius_l");
  const auto M = forward_kinematics(s, s.zero_pose());
  EXPECT_LT((handle_position(s, M, w) - tip_positions(s, M)[static_cast<size_t>(w.bone)]).norm(), 1e-15);
  EXPECT_EQ(joint_name(s, s.bone_index("tibia_l"), false), "knee_l");
  EXPECT_EQ(segment_name("radius_l"), "forearm_l");
  EXPECT_EQ(find_handle(s, hs, "nose"), -1);
}

TEST(JointHandles, IkChainIsTheDraggedLimbOnly) {
  const Skeleton s = default_skeleton();
  const auto hs = joint_handles(s);
  const auto chain = [&](const std::string& n) { return names(s, ik_chain(s, handle(s, hs, n))); };
  using V = std::vector<std::string>;
  EXPECT_EQ(chain("wrist_l"), (V{"radius_l", "humerus_l", "clavicle_l"}));
  EXPECT_EQ(chain("elbow_r"), (V{"humerus_r", "clavicle_r"}));
  EXPECT_EQ(chain("shoulder_l"), (V{"clavicle_l"}));
  EXPECT_EQ(chain("knee_r"), (V{"femur_r"}));
  EXPECT_EQ(chain("ankle_l"), (V{"tibia_l", "femur_l"}));
  EXPECT_EQ(chain("toe_l"), (V{"foot_l", "tibia_l", "femur_l"}));
  EXPECT_EQ(chain("head_top"), (V{"head", "neck"}));
  EXPECT_EQ(chain("neck"), (V{"thorax", "back"}));
  EXPECT_EQ(chain("hip_l"), (V{"root"}));
  EXPECT_TRUE(chain("pelvis").empty());
}

TEST(JointHandles, WristDragTurnsOnlyThatArm) {
  const Skeleton s = default_skeleton();
  const auto hs = joint_handles(s);
  const Eigen::VectorXd a = a_pose(s);
  const auto& w = handle(s, hs, "wrist_l");
  const auto M = forward_kinematics(s, a);
  const Eigen::Vector3d goal = handle_position(s, M, w) + Eigen::Vector3d(0.05, -0.15, 0.10);
  IkOptions o;
  o.move_tip = true;
  o.chain = ik_chain(s, w);
  const Eigen::VectorXd th = ik_move_joint(s, a, w.bone, goal, o);
  const auto M2 = forward_kinematics(s, th);
  EXPECT_LT((handle_position(s, M2, w) - goal).norm(), 0.002);
  std::set<int> arm;
  for (int b : o.chain) arm.insert(b);
  for (int b = 0; b < s.bone_count(); ++b) {
    const bool in_arm = arm.count(b) > 0;
    for (size_t k = 0; k < s.bones[static_cast<size_t>(b)].dofs.size(); ++k) {
      const int i = s.dof_offset(b) + static_cast<int>(k);
      if (!in_arm) {
        EXPECT_EQ(th[i], a[i]) << s.bones[static_cast<size_t>(b)].name;
      }
      EXPECT_GE(th[i], s.bones[static_cast<size_t>(b)].dofs[k].lo - 1e-12);
      EXPECT_LE(th[i], s.bones[static_cast<size_t>(b)].dofs[k].hi + 1e-12);
    }
  }
  // Every joint off the left arm stays exactly where it was.
  for (const auto& h : hs) {
    if (h.name.find("_l") != std::string::npos && (h.name.rfind("shoulder", 0) == 0 || h.name.rfind("elbow", 0) == 0 || h.name.rfind("wrist", 0) == 0))
      continue;
    EXPECT_EQ(handle_position(s, M2, h), handle_position(s, M, h)) << h.name;
  }
}
