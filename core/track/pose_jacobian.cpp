#include "core/track/pose_jacobian.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace tt::track {

PoseDerivatives pose_derivatives(const body::Skeleton& s, const Eigen::VectorXd& theta,
                                 const std::vector<Eigen::Matrix4d>& rest_inverse) {
  PoseDerivatives d;
  const int nb = s.bone_count();
  d.M.resize(nb);
  d.H.resize(nb);
  d.chain.resize(nb);
  const int nd = s.dof_count();
  d.axis.resize(nd);
  d.pivot.resize(nd);
  d.rotation.resize(nd);
  int k = 0;
  for (int b = 0; b < nb; ++b) {
    const body::Bone& bone = s.bones[b];
    Eigen::Matrix4d A = (bone.parent < 0 ? Eigen::Matrix4d::Identity() : d.M[bone.parent]) * bone.rest_offset;
    if (bone.parent >= 0) d.chain[b] = d.chain[bone.parent];
    for (const auto& dof : bone.dofs) {
      d.rotation[k] = dof.type == body::DofType::kRotation;
      d.axis[k] = A.block<3, 1>(0, dof.axis) * (d.rotation[k] ? M_PI / 180.0 : 1.0);
      d.pivot[k] = A.topRightCorner<3, 1>();
      d.chain[b].push_back(k);
      A = A * body::dof_transform(dof, theta[k]);
      ++k;
    }
    d.M[b] = A;  // Eq. 1
    d.H[b] = A * rest_inverse[b];
  }
  return d;
}

void add_point_jacobian(const PoseDerivatives& d, int bone, const Eigen::Vector3d& p, double w,
                        Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J) {
  for (int i : d.chain[bone]) {
    if (d.rotation[i]) J.col(i) += w * d.axis[i].cross(p - d.pivot[i]);
    else J.col(i) += w * d.axis[i];
  }
}

void skinned_vertex_jacobian(const PoseDerivatives& d, const body::SkinWeights& w, size_t k,
                             const geometry::Vec3f& rest_k, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J) {
  J.setZero();
  const Eigen::Vector4d r(rest_k.x(), rest_k.y(), rest_k.z(), 1.0);
  for (int i = 0; i < body::kMaxInfluences; ++i) {
    const int b = w.bone[k][i];
    if (b < 0 || w.weight[k][i] == 0.f) continue;
    const Eigen::Vector3d pb = (d.H[b] * r).head<3>();
    add_point_jacobian(d, b, pb, w.weight[k][i], J);
  }
}

Eigen::Matrix<double, 2, 3> projection_jacobian(const capture::Projector& proj, const Eigen::Vector3d& Xc) {
  const double z = Xc.z(), iz = 1.0 / z;
  Eigen::Matrix<double, 2, 3> dn;  // d(x/z, y/z)/dXc
  dn << iz, 0, -Xc.x() * iz * iz, 0, iz, -Xc.y() * iz * iz;
  Eigen::Matrix2d dd = Eigen::Matrix2d::Identity();
  if (proj.distorted) {
    const Eigen::Vector2d xn(Xc.x() * iz, Xc.y() * iz);
    const double h = 1e-6;
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[c] = h;
      dd.col(c) = (capture::distort_normalized(proj.dist, xn + e) - capture::distort_normalized(proj.dist, xn - e)) / (2 * h);
    }
  }
  Eigen::Matrix2d Kp;
  Kp << proj.fx, proj.skew, 0, proj.fy;
  return Kp * dd * dn;
}

}  // namespace tt::track
