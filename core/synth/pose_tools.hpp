#pragma once
// Bone roles (what a bone is, whatever the rig calls it) and the subject's base pose: the
// pose the synthetic subject stands in (by default the A-pose: arms lowered 45° away from the
// body, elbows slightly bent, feet on the table), computed for any skeleton with the default
// skeleton's bones.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"

namespace tt::synth {

enum class BoneRole {
  kOther,
  kRoot,
  kBack,
  kThorax,
  kNeck,
  kHead,
  kClavicle,
  kHumerus,
  kRadius,
  kHand,
  kFemur,
  kTibia,
  kFoot,
  kToes,
};

struct RoleOf {
  BoneRole role = BoneRole::kOther;
  int side = 0;  // -1 right, +1 left, 0 centre
};

/// The role of a bone from its name: the default skeleton's names ("humerus_l"), CMU's
/// ("lhumerus", "lowerback", "upperneck") and a few common rig spellings ("LeftArm").
RoleOf bone_role(const std::string& name);

/// Roles of all bones: by name, then for rigs that number their joints along chains
/// ("arm_joint_L_2", "leg_joint_R_1", "torso_joint_3", "neck_joint_1") by depth along the chain.
std::vector<RoleOf> bone_roles(const body::Skeleton& s);

/// Index of the bone with the given role and side, or -1.
int find_bone(const body::Skeleton& s, BoneRole role, int side = 0);

/// Body axes of a skeleton in the table frame at pose θ: up (+z), the subject's left (from the
/// right hip to the left hip, made horizontal) and forward (= left × up).
struct BodyAxes {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();
  Eigen::Vector3d forward = -Eigen::Vector3d::UnitY();
};
BodyAxes body_axes(const body::Skeleton& s, const Eigen::VectorXd& theta);

struct BasePoseOptions {
  double arm_down_deg = 45.0;  // upper arms this far below horizontal (45: the A-pose)
  double elbow_deg = 15.0;     // elbow flexion
  bool exact_arms = false;     // also raise arms that rest lower (else rest poses near an A-pose stay)
};

/// The A-pose from θ = 0 (clamped to the limits): body::a_pose for rigs with the default
/// skeleton's names, else each humerus rotated (Gauss-Newton on its rotational freedoms, within
/// limits) so the upper arm points arm_down_deg below horizontal, outward; arms already lower
/// are left alone unless exact_arms. Then the elbows are bent forward by elbow_deg. Legs and
/// root stay still.
Eigen::VectorXd base_pose(const body::Skeleton& s, const BasePoseOptions& o = {});

/// Angle in degrees between the upper arm (humerus joint to its tip) and the horizontal plane
/// (positive below), for side ±1; NaN when the skeleton has no such humerus.
double arm_down_angle_deg(const body::Skeleton& s, const Eigen::VectorXd& theta, int side);

}  // namespace tt::synth
