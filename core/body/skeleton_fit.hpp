#pragma once
// Skeleton fitting to a body mesh (the paper's Sec. 3.1.1): "locating approximate joint
// positions in the initial geometry (detected through assumptions on body size) and optimizing
// the kinematic parameters and scales such that these joint position constraints are met using
// inverse kinematics". Also the studio's "move this joint here" (ik_move_joint).
//
// Bone scales: bone b's scale s_b (a 3-vector in b's own frame, isotropic except for the root)
// multiplies b's tip and the offsets of b's children in T_c, i.e. b's length.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"
#include "core/geometry/mesh.hpp"
#include "core/util/job.hpp"

namespace tt::body {

/// A position the fit should bring a bone's joint (tip = false) or tip (tip = true) to.
struct JointTarget {
  std::string name;        // "knee_l", ... for messages and the studio
  int bone = -1;
  bool tip = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

/// The skeleton with per-bone scales applied (scales.size() == bone_count()).
Skeleton scaled_skeleton(const Skeleton& base, const std::vector<Eigen::Vector3d>& scales);

/// World position of a target's point (joint or tip) at θ.
Eigen::Vector3d target_point(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M, const JointTarget& t);

/// Automatic guess of the default skeleton's joints on a body standing in the table frame (z up,
/// feet on the lowest point, arms down and away from the body, e.g. an A-pose), from horizontal
/// cross-sections of the mesh (filled and split into connected regions) and body proportions
/// (Winter, "Biomechanics and Motor Control of Human Movement", segment lengths as fractions of
/// stature H). Works on visual hulls (fatter than the body, arms merged with the torso near the
/// armpits, 100k+ vertices):
///  - facing: the left-right axis is the principal axis of the body's horizontal spread, the
///    front is where the soles reach beyond the shanks (the subject need not face -y);
///  - legs: traced up from the shanks to where they join (the crotch); hips on the thighs' axes;
///  - arms: the longest chain of separate regions on each side, traced up from the hands, then
///    along the outer side of the merged torso up to shoulder height;
///  - spine and head: torso centres at proportional heights.
/// Needs the default skeleton's bone names. InputError only when the mesh clearly shows no
/// standing person (too small or flat, no two legs at shank height); a missing arm or an odd
/// crotch falls back to proportions with a warning.
struct JointGuess {
  std::vector<JointTarget> targets;   // in the table frame
  double facing_deg = 0;              // yaw of the subject: 0 = facing -y (left +x), 90 = facing +x
  std::vector<std::string> warnings;
};
JointGuess guess_joints(const Skeleton& base, const geometry::Mesh& body);
std::vector<JointTarget> guess_joint_targets(const Skeleton& base, const geometry::Mesh& body);  // guess_joints().targets

struct FitOptions {
  int max_iterations = 60;
  bool fit_scales = true;
  bool symmetric_scales = true;   // left and right bones share a scale
  double scale_lo = 0.5, scale_hi = 2.0;
  double angle_prior = 0.002;     // weight (metres of residual per degree) keeping angles near the start
  double scale_prior = 0.05;      // weight (metres per unit of log scale) keeping scales near the body scale
};

struct FitResult {
  Skeleton skeleton;              // base with the fitted scales (rest pose = zero pose)
  Eigen::VectorXd theta;          // θ_pose: the pose of the body, within limits
  std::vector<Eigen::Vector3d> scales;
  std::vector<JointTarget> targets;
  std::vector<double> target_error_m;  // per target after the fit
  double mean_error_m = 0, max_error_m = 0;
  int iterations = 0;
  double facing_deg = 0;          // fit_skeleton: the subject's facing found by guess_joints
  std::vector<std::string> warnings;
};

/// IK: scales, root pose and angles (within limits) so that the joints meet the targets.
/// theta0 empty: the A-pose (a_pose) placed at the targets' centre.
FitResult fit_skeleton_to_targets(const Skeleton& base, const std::vector<JointTarget>& targets,
                                  const Eigen::VectorXd& theta0 = {}, const FitOptions& options = {},
                                  const JobContext* job = nullptr);

/// guess_joints + fit_skeleton_to_targets (run in the subject's own frame, then turned by its facing).
FitResult fit_skeleton(const Skeleton& base, const geometry::Mesh& body, const FitOptions& options = {},
                       const JobContext* job = nullptr);

struct IkOptions {
  bool move_tip = false;          // move the bone's tip instead of its joint
  int max_iterations = 40;
  double stay_weight = 0.0005;    // metres per degree: prefer small changes of the angles
  std::vector<int> pinned;        // bones whose joints must stay where they are (e.g. the feet)
  /// When not empty: only these bones' rotations turn (e.g. joint_handles.hpp's ik_chain), each
  /// kept near its start by stay_weight times its stiffness (1 where chain_stiffness is short).
  std::vector<int> chain;
  std::vector<double> chain_stiffness;
};

/// Moves one joint (or tip) of a posed skeleton towards target by changing the angles of its
/// ancestors (or of `chain`; and the root's translation when it is the root), within limits;
/// returns the new θ, in which no other freedom changed.
Eigen::VectorXd ik_move_joint(const Skeleton& s, const Eigen::VectorXd& theta, int bone,
                              const Eigen::Vector3d& target, const IkOptions& options = {});

}  // namespace tt::body
