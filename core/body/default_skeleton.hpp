#pragma once
// The default tracking skeleton (paper Table 1 plus neck and head, 34 freedoms), shipped as
// assets/skeleton/default.json (derived from CMU subject 01 by `turntable make-skeleton`) and
// embedded in the binary. Root at the pelvis, table frame z up, metres, zero pose = rest pose.
//
// Frame and pose: z up, the subject faces -y and its left is +x; the lowest point of the feet
// (the toe tips) lies on z = 0 and the root (pelvis) on x = y = 0 in the zero pose. The zero
// pose is CMU's rest pose: standing straight, arms stretched out sideways (a T-pose).
// Bones (parents first): root, back, thorax, neck, head, clavicle_l, humerus_l, radius_l,
// clavicle_r, humerus_r, radius_r, femur_l, tibia_l, foot_l, femur_r, tibia_r, foot_r.
// Freedoms: root tx ty tz (table frame) then rz ry rx (R = Rz Ry Rx, yaw outermost); every other
// bone rotates about the axes of its CMU axis frame with CMU's order (R = Rz Ry Rx, listed as
// rz, ry, rx): back, thorax, neck, head rz ry rx; clavicles rz ry; humeri and femurs rz rx;
// radii and tibias rx; feet none. Limits: Table 1 (with the mirror image for the other side,
// as in CMU's ASF), radius and tibia rx in [0.01, 170] as in Table 1 (so the zero pose is 0.01°
// outside those two limits; clamp() fixes that), neck and head CMU's own lowerneck/head limits
// (rx [-20, 45], ry and rz [-30, 30]).
// CMU bones between ours are folded into fixed offsets: lhipjoint/rhipjoint into the femurs' T_b,
// upperback into thorax's, upperneck into head's; tips reach the next kept joint (back's tip is
// the thorax joint, neck's the head joint), the radius tip is the wrist, the foot tip the toe tip.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/body/asf_amc.hpp"
#include "core/body/skeleton.hpp"

namespace tt::body {

/// The shipped default skeleton (parsed once, returned by copy).
Skeleton default_skeleton();

/// The derivation behind the asset: the Table 1 skeleton from a CMU ASF skeleton (subject 01).
/// Throws InputError naming the missing CMU bone when the ASF lacks one.
Skeleton make_default_skeleton(const AsfSkeleton& cmu);

/// Freedoms the tracking adds to Table 1's arms (not in the paper): the elbow's sideways bend
/// (radius rz, after its hinge) and the clavicle's roll (rx), each within 20 degrees of zero. A
/// skinned body's forearm and shoulder girdle move on these axes too, which a hinge elbow and a
/// two-axis clavicle cannot follow. Returns the skeleton with them and `theta` with a zero for
/// each; a bone that has the freedom already or is missing is left as it is.
std::pair<Skeleton, Eigen::VectorXd> with_arm_freedoms(const Skeleton& s, const Eigen::VectorXd& theta);

/// Index of the named bone; InputError "<where>: no bone <name>" when absent.
int require_bone(const Skeleton& s, const std::string& name, const std::string& where = "skeleton");

/// The bones whose positions E_kin (Eq. 6) keeps on the ground: "foot_l", "foot_r" when present,
/// else every leaf bone whose name starts with "foot" or contains "foot"/"Foot".
std::vector<int> foot_bones(const Skeleton& s);

/// Index in θ of a freedom given as "bone.rx"; -1 when absent.
int dof_index(const Skeleton& s, const std::string& bone, const std::string& dof);

/// A-pose: the zero pose with both upper arms lowered in the frontal plane to arm_down_deg below
/// horizontal (away from the body), elbows and knees at their lower limit. Works for the default
/// skeleton and for any skeleton with humerus_l/humerus_r bones and rotational freedoms.
Eigen::VectorXd a_pose(const Skeleton& s, double arm_down_deg = 45.0);

}  // namespace tt::body
