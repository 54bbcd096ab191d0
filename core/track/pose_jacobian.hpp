#pragma once
// Analytic derivatives of forward kinematics (Eq. 1) and linear blend skinning (Eq. 2) with
// respect to the pose θ (rotations in degrees, translations in metres, as the skeleton).
// For freedom i of bone a, with A_i = M_P(a) T_a E_0 .. E_{i-1} the frame just before its
// elementary transform: a rotation about axis k moves a point p of any descendant bone by
// dp/dθ_i = (π/180) ω_i × (p - o_i), ω_i = A_i e_k, o_i = origin of A_i; a translation moves
// it by A_i e_k. A skinned vertex v = Σ_b w_b H_b v̂ has dv/dθ_i = Σ_{b below i} w_b dp_b/dθ_i.
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/capture/camera.hpp"

namespace tt::track {

struct PoseDerivatives {
  std::vector<Eigen::Matrix4d> M;      // Eq. 1, per bone
  std::vector<Eigen::Matrix4d> H;      // H_b = M_b M̂_b^{-1}
  std::vector<Eigen::Vector3d> axis;   // per freedom: ω_i (per degree) or the translation direction
  std::vector<Eigen::Vector3d> pivot;  // per freedom: o_i
  std::vector<char> rotation;          // per freedom
  std::vector<std::vector<int>> chain; // per bone: the freedoms that move it (its own and its ancestors')
};

PoseDerivatives pose_derivatives(const body::Skeleton& s, const Eigen::VectorXd& theta,
                                 const std::vector<Eigen::Matrix4d>& rest_inverse);

/// Adds w * dp/dθ (3 x D) for a point p (table frame, current pose) rigidly attached to bone b.
void add_point_jacobian(const PoseDerivatives& d, int bone, const Eigen::Vector3d& p, double w,
                        Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J);

/// dv/dθ (3 x D) of skinned vertex k of the model (rest position rest_k, weights).
void skinned_vertex_jacobian(const PoseDerivatives& d, const body::SkinWeights& w, size_t k,
                             const geometry::Vec3f& rest_k, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J);

/// d(u, v)/dX (2 x 3) of the projection at the camera-frame point Xc, with the distortion part
/// by central differences of capture::distort_normalized (the rest analytic).
Eigen::Matrix<double, 2, 3> projection_jacobian(const capture::Projector& proj, const Eigen::Vector3d& Xc);

}  // namespace tt::track
