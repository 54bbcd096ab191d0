#pragma once
// The kinematic model of the paper's Sec. 3.1.1: a tree of bones, each placed in its parent's
// frame by a fixed transform T_b and moved by its freedoms R_b(θ_b), so that
//   M_b(θ) = M_P(b)(θ) T_b R_b(θ_b)                                   (Eq. 1)
// Pose vector θ: the freedoms of all bones in bone order (bone 0 is the root, parents come
// before children); rotations in degrees, translations in metres. R_b is the product of the
// bone's elementary transforms from left to right in the order of `dofs`.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace tt::body {

enum class DofType { kRotation, kTranslation };

struct Dof {
  DofType type = DofType::kRotation;
  int axis = 0;  // 0 = x, 1 = y, 2 = z of the bone's own frame
  double lo = -std::numeric_limits<double>::infinity();  // degrees or metres
  double hi = std::numeric_limits<double>::infinity();
  std::string name() const;  // "rx", "ty", ...
};

struct Bone {
  std::string name;
  int parent = -1;                                     // -1 for the root
  Eigen::Matrix4d rest_offset = Eigen::Matrix4d::Identity();  // T_b, in the parent's frame
  std::vector<Dof> dofs;                               // R_b(θ_b)
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();       // the bone's far end, in its own frame
};

struct Skeleton {
  std::vector<Bone> bones;

  int bone_count() const { return static_cast<int>(bones.size()); }
  int bone_index(const std::string& name) const;     // -1 when absent
  int dof_count() const;                             // size of θ
  int dof_offset(int bone) const;                    // first index of bone's freedoms in θ
  std::vector<int> children(int bone) const;
  Eigen::VectorXd zero_pose() const { return Eigen::VectorXd::Zero(dof_count()); }
  /// Clamps θ to the limits of every freedom.
  Eigen::VectorXd clamp(const Eigen::VectorXd& theta) const;
  /// The limits of every freedom in θ order (±infinity where unlimited).
  Eigen::VectorXd lower_limits() const;
  Eigen::VectorXd upper_limits() const;
  /// Names of the freedoms: "humerus_l.rx", ...
  std::vector<std::string> dof_names() const;
  /// Throws tt::InputError when parents do not precede children or sizes are inconsistent.
  void validate(const std::string& where) const;
};

/// Elementary transform of one freedom.
Eigen::Matrix4d dof_transform(const Dof& d, double value);

/// R_b(θ_b) for bone b, given the bone's values.
Eigen::Matrix4d local_motion(const Bone& b, const double* values);

/// Eq. 1 for all bones at once: M_b (bone frame -> table frame).
std::vector<Eigen::Matrix4d> forward_kinematics(const Skeleton& s, const Eigen::VectorXd& theta);

/// Joint positions (bone origins) and tips in the table frame.
std::vector<Eigen::Vector3d> joint_positions(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M);
std::vector<Eigen::Vector3d> tip_positions(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M);

/// JSON form (the asset and the project's skeleton.json); angles in degrees.
nlohmann::json skeleton_to_json(const Skeleton& s);
Skeleton skeleton_from_json(const nlohmann::json& j, const std::string& where);

/// Pose <-> JSON object {dof name: value}.
nlohmann::json pose_to_json(const Skeleton& s, const Eigen::VectorXd& theta);
Eigen::VectorXd pose_from_json(const Skeleton& s, const nlohmann::json& j, const std::string& where);

}  // namespace tt::body
