#pragma once
// Skinned carving of a refined hull. The union of per-bone hulls (Eq. 7) keeps a point when it
// is consistent with the silhouettes in the frame of ANY one bone, rigidly. Where bones blend
// (shoulders, hips, neck) the model does not move rigidly with one bone: a vertex there follows
// Eq. 2's blend of its bones, so a piece of volume that no single bone's views could carve (in
// front of a shoulder, hidden by the swinging arm in every side view) sticks out of the
// silhouettes once the model is posed. This pass removes it: every voxel inside the hull takes
// the skinning weights of the nearest model vertex, is posed by Eq. 2 at every tracked frame
// (v_t = Σ_b w_b H_b(θ_t) v̂, v̂ the point unposed at frame 0's pose) and is carved when it
// falls outside the silhouettes there (by more than tol_px, in more than outlier_views views).
// The result is the zero level set of max(signed distance to the hull, carving field), meshed
// by marching tetrahedra on the hull's own voxel grid: closed, 2-manifold, largest component.
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/geometry/mesh.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/job.hpp"

namespace tt::refine {

struct SkinnedCarveOptions {
  double voxel_m = 0.005;     // grid spacing (the hull's voxel size)
  double tol_px = 1.0;        // a point is outside a view when beyond its silhouette by more than this
  int outlier_views = 0;      // views a point may fall outside of and still be kept (at most 15)
  double max_weight_distance_m = 0.3;  // points farther from every model vertex keep their hull sign
  double max_depth_m = 0.08;  // points deeper below the hull's surface are kept untested (the core of the torso)
};

struct SkinnedCarveResult {
  geometry::Mesh mesh;              // in the table frame at frame 0, like the hull
  long long inside_voxels = 0;      // grid points inside the hull
  long long carved_voxels = 0;      // of those, carved by the skinned test
  double seconds = 0;
};

/// Carves `hull` (table frame at frame 0, closed) by the skinned model `model` posed at `poses`
/// (one per capture frame; the hull and the model's frame-0 pose are poses[0]) against the
/// silhouettes of `sils`. Honours the stop token. Throws InputError when nothing is left.
SkinnedCarveResult skinned_carve(const geometry::Mesh& hull, const body::SkinnedModel& model,
                                 const std::vector<Eigen::VectorXd>& poses, const capture::Capture& cap,
                                 const silhouette::SilhouetteSet& sils, const SkinnedCarveOptions& opt,
                                 const JobContext& ctx);

}  // namespace tt::refine
