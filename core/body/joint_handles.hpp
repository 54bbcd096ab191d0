#pragma once
// The joints an operator places (issue 24, item 2): one handle per distinct joint of a skeleton,
// named as a joint ("elbow_l", "wrist_r", "knee_l", "head_top"), and the chain of bones that
// inverse kinematics may turn when a handle is dragged.
//
// A handle is a bone's origin or, for a bone without children, its tip (the wrist is the
// radius's tip, the toe the foot's, the head top the head's). Origins that coincide by
// construction (a zero offset from the parent's origin, or siblings with the same offset) are
// one handle, named after the first such bone: the default skeleton's root and back are the
// pelvis; neck and both clavicles the neck. Bone names stay what files use; these names are
// for people (the default skeleton's joints, as the skeleton fit names its targets; a bone of
// another skeleton is named after itself).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"

namespace tt::body {

struct JointHandle {
  std::string name;          // "elbow_l"
  int bone = -1;             // the bone whose origin (tip = false) or tip (tip = true) it is
  bool tip = false;
  std::vector<int> origins;  // tip = false: every bone whose origin is this point (bone first)
};

/// The handles of a skeleton, in bone order (a bone's origin, then its tip when it has one).
std::vector<JointHandle> joint_handles(const Skeleton& s);

/// Index of the handle named `name` in `handles`; a bone name gives the handle at that bone's
/// origin. -1 when neither.
int find_handle(const Skeleton& s, const std::vector<JointHandle>& handles, const std::string& name);

/// The handle's point in the table frame for frames M (forward_kinematics).
Eigen::Vector3d handle_position(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M, const JointHandle& h);

/// A person's name for bone b's origin or tip ("elbow_l" for radius_l's origin, "wrist_l" for
/// its tip); the bone's own name (with "_end" for a tip) on bones the table does not know.
std::string joint_name(const Skeleton& s, int bone, bool tip);
/// A person's name for the bone itself ("forearm_l" for radius_l).
std::string segment_name(const std::string& bone_name);

/// The bones whose rotations inverse kinematics turns when the handle is dragged: the limb it
/// belongs to, from the handle up to (not including) the first bone where the skeleton branches
/// or the root. Wrist: radius, humerus, clavicle; elbow: humerus, clavicle; knee: femur; ankle:
/// tibia, femur; head top: head, neck; the neck: thorax, back. A handle whose only ancestor is the
/// root (a hip) turns the root. Empty for the root's own handle, which moves by translation.
std::vector<int> ik_chain(const Skeleton& s, const JointHandle& h);

}  // namespace tt::body
