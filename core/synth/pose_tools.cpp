#include "core/synth/pose_tools.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Dense>

#include "core/body/default_skeleton.hpp"

namespace tt::synth {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Base names (no side) -> role.
std::optional<BoneRole> base_role(const std::string& n) {
  static const std::vector<std::pair<const char*, BoneRole>> table = {
      {"root", BoneRole::kRoot},         {"hips", BoneRole::kRoot},          {"pelvis", BoneRole::kRoot},
      {"back", BoneRole::kBack},         {"lowerback", BoneRole::kBack},     {"upperback", BoneRole::kBack},
      {"spine", BoneRole::kBack},        {"spine1", BoneRole::kBack},        {"thorax", BoneRole::kThorax},
      {"chest", BoneRole::kThorax},      {"spine2", BoneRole::kThorax},      {"neck", BoneRole::kNeck},
      {"lowerneck", BoneRole::kNeck},    {"upperneck", BoneRole::kNeck},     {"neck1", BoneRole::kNeck},
      {"head", BoneRole::kHead},
      {"clavicle", BoneRole::kClavicle}, {"shoulder", BoneRole::kClavicle},  {"humerus", BoneRole::kHumerus},
      {"arm", BoneRole::kHumerus},       {"upperarm", BoneRole::kHumerus},   {"radius", BoneRole::kRadius},
      {"forearm", BoneRole::kRadius},    {"lowerarm", BoneRole::kRadius},    {"hand", BoneRole::kHand},
      {"wrist", BoneRole::kHand},        {"fingers", BoneRole::kHand},       {"thumb", BoneRole::kHand},
      {"femur", BoneRole::kFemur},       {"upleg", BoneRole::kFemur},        {"thigh", BoneRole::kFemur},
      {"tibia", BoneRole::kTibia},       {"leg", BoneRole::kTibia},          {"shin", BoneRole::kTibia},
      {"calf", BoneRole::kTibia},        {"foot", BoneRole::kFoot},          {"toes", BoneRole::kToes},
      {"toebase", BoneRole::kToes},
  };
  for (const auto& [k, r] : table)
    if (n == k) return r;
  return std::nullopt;
}

bool ends_with(const std::string& s, const std::string& e) {
  return s.size() > e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}
bool starts_with(const std::string& s, const std::string& p) { return s.size() > p.size() && s.rfind(p, 0) == 0; }

Eigen::Vector3d joint_of(const std::vector<Eigen::Matrix4d>& M, int b) { return M[b].topRightCorner<3, 1>(); }
Eigen::Vector3d tip_of(const body::Skeleton& s, const std::vector<Eigen::Matrix4d>& M, int b) {
  return M[b].topLeftCorner<3, 3>() * s.bones[b].tip + M[b].topRightCorner<3, 1>();
}

}  // namespace

RoleOf bone_role(const std::string& name) {
  const std::string n = lower(name);
  if (auto r = base_role(n)) return {*r, 0};
  // Suffix forms: humerus_l, upperarm.r, thigh_left.
  for (const auto& [suffix, side] : {std::pair{"_l", 1}, std::pair{"_r", -1}, std::pair{".l", 1}, std::pair{".r", -1},
                                     std::pair{"_left", 1}, std::pair{"_right", -1}})
    if (ends_with(n, suffix))
      if (auto r = base_role(n.substr(0, n.size() - std::string(suffix).size()))) return {*r, side};
  // Prefix forms: LeftArm, lhumerus.
  for (const auto& [prefix, side] : {std::pair{"left", 1}, std::pair{"right", -1}, std::pair{"l", 1}, std::pair{"r", -1}})
    if (starts_with(n, prefix))
      if (auto r = base_role(n.substr(std::string(prefix).size()))) return {*r, side};
  return {};
}

std::vector<RoleOf> bone_roles(const body::Skeleton& s) {
  std::vector<RoleOf> roles(static_cast<size_t>(s.bone_count()));
  std::vector<int> depth(static_cast<size_t>(s.bone_count()), 0);
  for (int b = 0; b < s.bone_count(); ++b) {
    roles[b] = bone_role(s.bones[b].name);
    if (s.bones[b].parent >= 0) depth[b] = depth[s.bones[b].parent] + 1;
  }
  // Rigs that number their joints along a chain ("Skeleton_arm_joint_L__2_", "leg_joint_R_1",
  // "torso_joint_3"): roles by depth along the chain.
  struct Chain {
    const char* key;
    std::vector<BoneRole> order;
    bool sided;
  };
  const Chain chains[] = {
      {"torso", {BoneRole::kRoot, BoneRole::kBack, BoneRole::kThorax}, false},
      {"neck", {BoneRole::kNeck, BoneRole::kHead}, false},
      {"arm", {BoneRole::kHumerus, BoneRole::kRadius, BoneRole::kHand}, true},
      {"leg", {BoneRole::kFemur, BoneRole::kTibia, BoneRole::kFoot, BoneRole::kToes}, true},
  };
  for (const Chain& ch : chains)
    for (int side : {1, -1, 0}) {
      if (ch.sided != (side != 0)) continue;
      std::vector<int> members;
      for (int b = 0; b < s.bone_count(); ++b) {
        if (roles[b].role != BoneRole::kOther) continue;
        const std::string n = lower(s.bones[b].name);
        if (n.find(std::string(ch.key) + "_joint") == std::string::npos) continue;
        if (ch.sided) {
          const std::string tag = std::string(ch.key) + "_joint_" + (side > 0 ? "l" : "r");
          if (n.find(tag) == std::string::npos) continue;
        }
        members.push_back(b);
      }
      std::stable_sort(members.begin(), members.end(), [&](int a, int b) { return depth[a] < depth[b]; });
      for (size_t i = 0; i < members.size() && i < ch.order.size(); ++i) roles[members[i]] = {ch.order[i], side};
    }
  return roles;
}

int find_bone(const body::Skeleton& s, BoneRole role, int side) {
  const std::vector<RoleOf> roles = bone_roles(s);
  for (int b = 0; b < s.bone_count(); ++b)
    if (roles[b].role == role && roles[b].side == side) return b;
  return -1;
}

BodyAxes body_axes(const body::Skeleton& s, const Eigen::VectorXd& theta) {
  BodyAxes a;
  const auto M = body::forward_kinematics(s, theta);
  for (BoneRole role : {BoneRole::kFemur, BoneRole::kHumerus, BoneRole::kClavicle}) {
    const int l = find_bone(s, role, 1), r = find_bone(s, role, -1);
    if (l < 0 || r < 0) continue;
    Eigen::Vector3d d = joint_of(M, l) - joint_of(M, r);
    d.z() = 0;
    if (d.norm() < 1e-6) continue;
    a.left = d.normalized();
    a.forward = a.left.cross(a.up);
    break;
  }
  return a;
}

double arm_down_angle_deg(const body::Skeleton& s, const Eigen::VectorXd& theta, int side) {
  const int h = find_bone(s, BoneRole::kHumerus, side);
  if (h < 0 || s.bones[h].tip.norm() < 1e-9) return std::numeric_limits<double>::quiet_NaN();
  const auto M = body::forward_kinematics(s, theta);
  const Eigen::Vector3d d = (tip_of(s, M, h) - joint_of(M, h)).normalized();
  return std::asin(std::clamp(-d.z(), -1.0, 1.0)) * 180.0 / M_PI;
}

namespace {

/// Rotates the humerus so that its direction meets `target` (unit); Gauss-Newton with a small
/// damping on the bone's rotational freedoms (numeric Jacobian), clamped to the limits.
void aim_bone(const body::Skeleton& s, int b, const Eigen::Vector3d& target, Eigen::VectorXd& theta) {
  std::vector<int> idx;
  const int off = s.dof_offset(b);
  for (size_t k = 0; k < s.bones[b].dofs.size(); ++k)
    if (s.bones[b].dofs[k].type == body::DofType::kRotation) idx.push_back(off + static_cast<int>(k));
  if (idx.empty()) return;
  auto dir = [&](const Eigen::VectorXd& th) {
    const auto M = body::forward_kinematics(s, th);
    return Eigen::Vector3d((tip_of(s, M, b) - joint_of(M, b)).normalized());
  };
  const int n = static_cast<int>(idx.size());
  for (int it = 0; it < 40; ++it) {
    const Eigen::Vector3d r = dir(theta) - target;
    if (r.norm() < 1e-7) break;
    Eigen::MatrixXd J(3, n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd tp = theta, tm = theta;
      tp[idx[k]] += 0.01;
      tm[idx[k]] -= 0.01;
      J.col(k) = (dir(tp) - dir(tm)) / 0.02;
    }
    const Eigen::MatrixXd A = J.transpose() * J + 1e-6 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd step = A.ldlt().solve(-J.transpose() * r);
    const double longest = step.cwiseAbs().maxCoeff();
    if (longest > 20.0) step *= 20.0 / longest;  // degrees per iteration
    for (int k = 0; k < n; ++k) theta[idx[k]] += step[k];
    theta = s.clamp(theta);
  }
}

/// Bends the elbow by about `deg`: the rotational freedom and sign of the forearm that moves the
/// wrist forward the most while really bending (not twisting) the arm.
void bend_elbow(const body::Skeleton& s, int radius, int humerus, const Eigen::Vector3d& forward, double deg,
                Eigen::VectorXd& theta) {
  const auto M0 = body::forward_kinematics(s, theta);
  const Eigen::Vector3d wrist0 = tip_of(s, M0, radius);
  const Eigen::Vector3d upper = (tip_of(s, M0, humerus) - joint_of(M0, humerus)).normalized();
  const int off = s.dof_offset(radius);
  double best_score = 0;
  Eigen::VectorXd best = theta;
  for (size_t k = 0; k < s.bones[radius].dofs.size(); ++k) {
    if (s.bones[radius].dofs[k].type != body::DofType::kRotation) continue;
    for (double sign : {1.0, -1.0}) {
      Eigen::VectorXd th = theta;
      th[off + static_cast<int>(k)] += sign * deg;
      th = s.clamp(th);
      const auto M = body::forward_kinematics(s, th);
      const Eigen::Vector3d fore = (tip_of(s, M, radius) - joint_of(M, radius)).normalized();
      const double bend = std::acos(std::clamp(fore.dot(upper), -1.0, 1.0)) * 180.0 / M_PI;
      const double ahead = forward.dot(tip_of(s, M, radius) - wrist0);
      if (bend < 0.5 * deg || ahead <= 0) continue;
      if (ahead > best_score) {
        best_score = ahead;
        best = th;
      }
    }
  }
  theta = best;
}

}  // namespace

Eigen::VectorXd base_pose(const body::Skeleton& s, const BasePoseOptions& o) {
  Eigen::VectorXd theta = s.clamp(s.zero_pose());
  const BodyAxes axes = body_axes(s, theta);
  // The body room's A-pose for rigs with its bone names; the role-based solve below for others.
  if (s.bone_index("humerus_l") >= 0 && s.bone_index("humerus_r") >= 0) theta = body::a_pose(s, o.arm_down_deg);
  for (int side : {1, -1}) {
    const int h = find_bone(s, BoneRole::kHumerus, side);
    if (h < 0 || s.bones[h].tip.norm() < 1e-9) continue;
    const double off = arm_down_angle_deg(s, theta, side) - o.arm_down_deg;
    if (off < -2.0 || (o.exact_arms && off > 2.0)) {
      const auto M = body::forward_kinematics(s, theta);
      Eigen::Vector3d d = tip_of(s, M, h) - joint_of(M, h);
      Eigen::Vector3d out = d - d.dot(axes.up) * axes.up;
      if (out.norm() < 1e-6) out = side * axes.left;  // outward, on the arm's own side
      out.normalize();
      const double a = o.arm_down_deg * M_PI / 180.0;
      aim_bone(s, h, (std::cos(a) * out - std::sin(a) * axes.up).normalized(), theta);
    }
    const int r = find_bone(s, BoneRole::kRadius, side);
    if (r >= 0 && s.bones[r].tip.norm() > 1e-9 && o.elbow_deg > 0)
      bend_elbow(s, r, h, axes.forward, o.elbow_deg, theta);
  }
  return theta;
}

}  // namespace tt::synth
