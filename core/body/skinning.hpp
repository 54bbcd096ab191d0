#pragma once
// Linear blend skinning (Eq. 2): v_k(θ) = Σ_b w_kb H_b(θ) v̂_k with H_b = M_b(θ) M̂_b^{-1},
// M̂_b = M_b(0) the rest transforms; and its inverse for a mesh already posed by θ_pose.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"
#include "core/geometry/mesh.hpp"

namespace tt::body {

constexpr int kMaxInfluences = 4;

/// Up to 4 influences per vertex; unused slots have bone -1 and weight 0; weights sum to 1.
struct SkinWeights {
  std::vector<std::array<int, kMaxInfluences>> bone;
  std::vector<std::array<float, kMaxInfluences>> weight;
  size_t size() const { return bone.size(); }
  /// Weight of bone b at vertex k (0 when not an influence).
  float of(size_t k, int b) const;
};

/// A mesh in rest pose (θ = 0) attached to a skeleton.
struct SkinnedModel {
  Skeleton skeleton;
  geometry::Mesh rest;       // v̂_k, in the table frame at θ = 0
  SkinWeights weights;
};

/// H_b = M_b M̂_b^{-1} for all bones.
std::vector<Eigen::Matrix4d> skinning_transforms(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M);

/// Eq. 2 for every vertex, given H_b.
std::vector<geometry::Vec3f> skin_vertices(const std::vector<geometry::Vec3f>& rest, const SkinWeights& w,
                                           const std::vector<Eigen::Matrix4d>& H);

/// The posed mesh (positions and normals) of a model at pose θ.
geometry::Mesh pose_mesh(const SkinnedModel& model, const Eigen::VectorXd& theta);

/// The inverse of Eq. 2: rest vertices from vertices posed by θ_pose,
/// v̂_k = (Σ_b w_kb H_b(θ_pose))^{-1} v_k.
std::vector<geometry::Vec3f> unpose_vertices(const Skeleton& s, const std::vector<geometry::Vec3f>& posed,
                                             const SkinWeights& w, const Eigen::VectorXd& theta_pose);

}  // namespace tt::body
