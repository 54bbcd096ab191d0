#include "core/body/mirror.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

namespace tt::body {

Eigen::Matrix4d SagittalPlane::reflection() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() -= 2.0 * normal * normal.transpose();
  m.topRightCorner<3, 1>() = 2.0 * point.dot(normal) * normal;
  return m;
}

std::vector<std::pair<int, int>> side_pairs(const Skeleton& s, bool left_to_right) {
  const std::string from = left_to_right ? "_l" : "_r", to = left_to_right ? "_r" : "_l";
  std::vector<std::pair<int, int>> pairs;
  for (int b = 0; b < s.bone_count(); ++b) {
    const std::string& n = s.bones[static_cast<size_t>(b)].name;
    if (n.size() > 2 && n.ends_with(to)) {
      const int src = s.bone_index(n.substr(0, n.size() - 2) + from);
      if (src >= 0) pairs.emplace_back(src, b);
    }
  }
  return pairs;
}

namespace {

Eigen::Matrix3d rot(const Eigen::Matrix4d& m) { return m.topLeftCorner<3, 3>(); }

// The root's left-right axis in its own frame: the root axis closest to the mean left-minus-right
// offset of the pairs in the zero pose (+x for the default skeleton).
Eigen::Vector3d lateral_in_root(const Skeleton& s) {
  const auto M0 = forward_kinematics(s, s.zero_pose());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (auto [l, r] : side_pairs(s, true))
    sum += rot(M0[0]).transpose() * (M0[static_cast<size_t>(l)].topRightCorner<3, 1>() - M0[static_cast<size_t>(r)].topRightCorner<3, 1>());
  if (sum.norm() < 1e-9) return Eigen::Vector3d::UnitX();
  Eigen::Index i = 0;
  sum.cwiseAbs().maxCoeff(&i);
  return Eigen::Vector3d::Unit(i) * (sum[i] > 0 ? 1.0 : -1.0);
}

// A signed permutation with determinant -1 nearest to d (the flip between a pair's frames), or
// false when d is not close to one.
bool signed_flip(const Eigen::Matrix3d& d, Eigen::Matrix3d& out) {
  out.setZero();
  for (int j = 0; j < 3; ++j) {
    Eigen::Index i = 0;
    d.col(j).cwiseAbs().maxCoeff(&i);
    if (std::abs(d(i, j)) < 0.8 || out.row(i).cwiseAbs().sum() > 0) return false;
    out(i, j) = d(i, j) > 0 ? 1.0 : -1.0;
  }
  return out.determinant() < 0;
}

std::string fmt_angle(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

}  // namespace

SagittalPlane sagittal_plane(const Skeleton& s, const Eigen::VectorXd& theta) {
  const auto M = forward_kinematics(s, theta);
  SagittalPlane p;
  p.point = M[0].topRightCorner<3, 1>();
  p.normal = (rot(M[0]) * lateral_in_root(s)).normalized();
  return p;
}

MirrorResult mirror_side(const Skeleton& s, const Eigen::VectorXd& theta, bool left_to_right) {
  MirrorResult out{s, theta, sagittal_plane(s, theta), {}, {}, {}};
  const auto pairs = side_pairs(s, left_to_right);
  if (pairs.empty()) return out;
  const Eigen::Matrix4d S = out.plane.reflection();
  const auto M = forward_kinematics(s, theta);
  // The flip between each pair's frames, from the zero pose: D_b = R_a^T S0 R_b.
  const auto M0 = forward_kinematics(s, s.zero_pose());
  const Eigen::Vector3d n0 = rot(M0[0]) * lateral_in_root(s);
  const Eigen::Matrix3d S0 = Eigen::Matrix3d::Identity() - 2.0 * n0 * n0.transpose();
  std::vector<int> partner(s.bones.size(), -1);  // destination -> source
  std::vector<Eigen::Matrix3d> flip(s.bones.size(), Eigen::Matrix3d::Identity());
  for (auto [a, b] : pairs) {
    Eigen::Matrix3d d;
    if (!signed_flip(rot(M0[static_cast<size_t>(a)]).transpose() * S0 * rot(M0[static_cast<size_t>(b)]), d)) {
      out.skipped.push_back(s.bones[static_cast<size_t>(b)].name + ": its frame is no mirror image of " + s.bones[static_cast<size_t>(a)].name + "'s");
      continue;
    }
    // Freedom k of the source about (along) axis e_k becomes the destination's about D^T e_k.
    const Bone& src = s.bones[static_cast<size_t>(a)];
    const Bone& dst = s.bones[static_cast<size_t>(b)];
    bool ok = src.dofs.size() == dst.dofs.size();
    std::vector<double> value(dst.dofs.size());
    for (size_t k = 0; ok && k < src.dofs.size(); ++k) {
      const Eigen::Vector3d v = d.transpose() * Eigen::Vector3d::Unit(src.dofs[k].axis);
      Eigen::Index j = 0;
      v.cwiseAbs().maxCoeff(&j);
      ok = dst.dofs[k].type == src.dofs[k].type && dst.dofs[k].axis == static_cast<int>(j);
      // A rotation conjugated by a reflection turns the other way: R_{s e_j}(-θ) = R_{e_j}(-s θ).
      const double x = theta[s.dof_offset(a) + static_cast<int>(k)];
      value[k] = src.dofs[k].type == DofType::kRotation ? -v[j] * x : v[j] * x;
    }
    if (!ok) {
      out.skipped.push_back(dst.name + ": its freedoms do not match " + src.name + "'s");
      continue;
    }
    partner[static_cast<size_t>(b)] = a;
    flip[static_cast<size_t>(b)] = d;
    for (size_t k = 0; k < value.size(); ++k) out.theta[s.dof_offset(b) + static_cast<int>(k)] = value[k];
  }
  // Structure, parents first: M_b' = S M_a D_b wherever the angles allow it.
  for (auto [a_unused, b] : pairs) {
    (void)a_unused;
    const int a = partner[static_cast<size_t>(b)];
    if (a < 0) continue;
    const Bone& src = s.bones[static_cast<size_t>(a)];
    Bone& dst = out.skeleton.bones[static_cast<size_t>(b)];
    Eigen::Matrix4d D = Eigen::Matrix4d::Identity();
    D.topLeftCorner<3, 3>() = flip[static_cast<size_t>(b)];
    const int p = dst.parent;
    if (p >= 0 && partner[static_cast<size_t>(p)] == src.parent && src.parent >= 0) {
      // Both parents mirrored: T_b' = D_p^T T_a D_b.
      Eigen::Matrix4d Dp = Eigen::Matrix4d::Identity();
      Dp.topLeftCorner<3, 3>() = flip[static_cast<size_t>(p)];
      dst.rest_offset = Dp.transpose() * src.rest_offset * D;
    } else {
      // Hanging from a bone that stays: T_b' = M_p^-1 S M_P(a) T_a D_b (for any angles of a).
      const Eigen::Matrix4d Mpa = src.parent < 0 ? Eigen::Matrix4d::Identity() : M[static_cast<size_t>(src.parent)];
      const Eigen::Matrix4d Mp = p < 0 ? Eigen::Matrix4d::Identity() : M[static_cast<size_t>(p)];
      Eigen::Matrix4d T = Mp.inverse() * S * Mpa * src.rest_offset * D;
      T.topLeftCorner<3, 3>() = Eigen::Quaterniond(Eigen::Matrix3d(T.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
      T.row(3) << 0, 0, 0, 1;
      dst.rest_offset = T;
    }
    dst.tip = flip[static_cast<size_t>(b)].transpose() * src.tip;
    // Partners that started at one point (the clavicles) are now apart by twice that point's
    // distance from the plane.
    if (p == src.parent && p >= 0 && (s.bones[static_cast<size_t>(b)].rest_offset.topRightCorner<3, 1>() - src.rest_offset.topRightCorner<3, 1>()).norm() < 1e-9) {
      const Eigen::Vector3d at = M[static_cast<size_t>(a)].topRightCorner<3, 1>();
      const double gap_mm = 1000 * (out.plane.reflect(at) - at).norm();
      if (gap_mm > 1.0) {
        char m[200];
        std::snprintf(m, sizeof m, "%s now starts %.0f mm from %s (their common joint is %.0f mm off the sagittal plane)", dst.name.c_str(), gap_mm,
                      src.name.c_str(), gap_mm / 2);
        out.notes.push_back(m);
      }
    }
    // Angles within the destination's own limits (give or take the 0.01° by which the zero pose
    // is off the elbows' and knees' limits, default_skeleton.hpp).
    for (size_t k = 0; k < dst.dofs.size(); ++k) {
      double& x = out.theta[s.dof_offset(b) + static_cast<int>(k)];
      const double c = std::clamp(x, dst.dofs[k].lo, dst.dofs[k].hi);
      if (std::abs(c - x) <= 0.05) continue;
      out.clamped.push_back(dst.name + "." + dst.dofs[k].name() + " " + fmt_angle(x) + " -> " + fmt_angle(c));
      x = c;
    }
  }
  return out;
}

}  // namespace tt::body
