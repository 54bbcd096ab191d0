#pragma once
// Automatic skinning weights by bone heat (Baran & Popović 2007, "Automatic Rigging and Animation
// of 3D Characters"; as in Pinocchio, Blender and libigl). For every bone b solve
//   (-Δ + H) w_b = H p_b
// on the surface, with Δ the cotangent Laplacian with area weights (multiplied through by the
// vertex areas A: (L + A H) w_b = A H p_b), H_kk = c / d_k² where d_k is the distance from vertex
// k to its nearest bones if they are visible from k (segment vertex -> nearest bone point crosses
// no triangle, and the bone lies on the inner side of the surface at k: "within reach"), else 0, and p_b(k) = 1/n when b is one of the n nearest visible bones of k.
// One sparse Cholesky factorisation (Eigen SimplicialLDLT), one solve per bone. Weights are
// clipped to [0, 1], those under min_weight dropped, the strongest 4 kept and renormalised to sum
// to exactly 1.
// Never silent: vertices left with no weight get their nearest bone (counted), mesh islands with
// no vertex seeing a bone are attached to their nearest bone (reported), a failed factorisation
// is retried with a small regularisation (reported), bones no vertex sees are listed; a mesh
// where no vertex sees any bone is an InputError naming the bones.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Sparse>

#include "core/body/skeleton.hpp"
#include "core/body/skinning.hpp"
#include "core/geometry/mesh.hpp"
#include "core/util/job.hpp"

namespace tt::body {

struct BoneHeatOptions {
  double heat_c = 1.0;          // H_kk = c / d_k²
  double min_weight = 0.01;     // weights below are dropped before renormalising
  double nearest_slack = 1.0001;  // bones within this factor of the nearest distance count as nearest
  /// false (Pinocchio, Blender): only the nearest bones count, H_kk = 0 when none is visible.
  /// true: when the nearest bones are hidden, the nearest bones that are visible count instead.
  bool nearest_visible = false;
  /// Skeleton overload: a leaf bone (no children) reaches on along its direction to the surface,
  /// as Pinocchio's embedded skeletons do (rig tips often stop short of finger tips, toes, head top).
  bool extend_leaf_bones = true;
  /// Bones (by index) that may receive weight; empty = all. Excluded bones are ignored entirely.
  std::vector<char> use_bone;
};

struct BoneHeatReport {
  int vertices = 0;
  int bones = 0;
  int components = 0;             // connected components of the mesh
  int islands_attached = 0;       // components with no vertex seeing a bone, tied to the nearest bone
  int vertices_without_visible_bone = 0;  // H_kk = 0 (heat only by diffusion), of which:
  int vertices_bone_outside = 0;   //   the nearest bone lies on the outer side of the surface there
  int vertices_bone_occluded = 0;  //   the segment to the nearest bone crosses the mesh
  int zero_sum_vertices = 0;      // vertices whose heat weights all vanished: nearest bone, weight 1
  bool factorisation_regularised = false;
  std::vector<std::string> bones_seen_by_no_vertex;
  std::vector<std::string> warnings;  // one line each, for logs and the studio
  double seconds_visibility = 0, seconds_factor = 0, seconds_solve = 0;
};

struct BoneHeatResult {
  SkinWeights weights;
  BoneHeatReport report;
};

using Segment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;  // (joint, tip)

/// Bone heat for bone segments (joint, tip) in the mesh's frame; names for messages.
BoneHeatResult bone_heat_weights(const geometry::Mesh& mesh, const std::vector<Segment>& bones,
                                 const std::vector<std::string>& names, const BoneHeatOptions& options = {},
                                 const JobContext* job = nullptr);

/// The same with every bone made of one or more segments (its distance is the nearest segment's).
BoneHeatResult bone_heat_weights_multi(const geometry::Mesh& mesh, const std::vector<std::vector<Segment>>& bones,
                                       const std::vector<std::string>& names, const BoneHeatOptions& options = {},
                                       const JobContext* job = nullptr);

/// Leaf bones of s (no children, non-zero tip) lengthened along their direction up to where they
/// leave the mesh (a small margin inside); other segments unchanged.
std::vector<Segment> extend_leaf_segments(const geometry::Mesh& mesh, const Skeleton& s, std::vector<Segment> segments);

/// Bone heat for a skeleton posed by θ (the mesh is in that pose, e.g. θ_pose of the fit).
BoneHeatResult bone_heat_weights(const geometry::Mesh& mesh, const Skeleton& s, const Eigen::VectorXd& theta,
                                 const BoneHeatOptions& options = {}, const JobContext* job = nullptr);

/// The cotangent stiffness matrix L (positive semi-definite: L_ij = -(cot α + cot β)/2,
/// L_ii = -Σ_j L_ij) and the vertex areas (a third of the incident triangles' areas).
void cotangent_laplacian(const geometry::Mesh& mesh, std::vector<Eigen::Triplet<double>>& L, std::vector<double>& area);

/// Closest point on segment [a, b] to p.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace tt::body
