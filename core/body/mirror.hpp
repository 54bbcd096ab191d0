#pragma once
// Mirroring one side of a posed skeleton onto the other (issue 24, item 2): bones "<name>_l" and
// "<name>_r" are pairs; after mirror_side every bone of the destination side has the frame, joint
// and tip of its partner reflected in the body's own sagittal plane, so the joint positions are
// mirrored exactly, and the bones between the sides (pelvis, spine, neck, head) stay as they are.
//
// The sagittal plane goes through the pelvis (the root's origin) with the pelvis's left-right axis
// as its normal (the root frame's x for the default skeleton); it turns and leans with the pelvis,
// and a foot on the floor is mirrored onto the floor.
//
// Each pair's bone frames differ by a flip of one local axis (the default skeleton's, from CMU:
// local x, so rx stays and ry, rz change sign); mirror_side finds that flip from the rest frames,
// maps each freedom of the source onto the destination's, and takes the source's lengths. A
// destination bone hanging from a middle bone (clavicle, femur) gets the offset that places it at
// its partner's mirror image: where the middle is off the plane (the default skeleton's spine is
// 7 mm left of the pelvis at the neck, and a spine bent sideways more so) the mirrored clavicle
// no longer starts where its partner does, which a note says. An angle beyond the destination's
// own limits (CMU's humerus rx limits are not each other's mirror image) is clamped and reported:
// then that limb is not exactly mirrored.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"

namespace tt::body {

struct SagittalPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();             // on the plane (the pelvis)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();           // unit, towards the body's left
  Eigen::Vector3d reflect(const Eigen::Vector3d& p) const { return p - 2.0 * (p - point).dot(normal) * normal; }
  /// The reflection as a 4x4 transform (determinant -1).
  Eigen::Matrix4d reflection() const;
};

/// The (source, destination) bone pairs: every "<x>_r" with a "<x>_l" (left_to_right), or the
/// other way, in the destination's bone order.
std::vector<std::pair<int, int>> side_pairs(const Skeleton& s, bool left_to_right);

/// The body's sagittal plane at pose θ (see above). Without pairs: the root's normal is its x axis.
SagittalPlane sagittal_plane(const Skeleton& s, const Eigen::VectorXd& theta);

struct MirrorResult {
  Skeleton skeleton;
  Eigen::VectorXd theta;
  SagittalPlane plane;
  std::vector<std::string> clamped;  // "humerus_r.rx 75.0 -> 60.0", one per angle cut by a limit
  std::vector<std::string> skipped;  // pairs whose freedoms do not correspond (left as they were)
  std::vector<std::string> notes;    // a pair that shared an origin and no longer does (the gap)
};

/// Makes the destination side the mirror image of the source side.
MirrorResult mirror_side(const Skeleton& s, const Eigen::VectorXd& theta, bool left_to_right);

}  // namespace tt::body
