#pragma once
// The built-in mannequin: a smooth, closed, human-proportioned body shaped around a skeleton.
// Built in the skeleton's A-pose (synth::base_pose) as the smooth union of tapered capsules and
// ellipsoids per body part (signed distance fields), meshed by marching tetrahedra, cut flat at
// the table (z = 0). Weights are smooth and analytic: a softmax over the parts' distances,
// summed per bone (at most 4 influences, sum 1). The rest mesh (θ = 0) is the A-pose mesh
// unposed by the inverse of Eq. 2, so posing it by the base pose gives the meshed shape back.
// Vertex colours are a procedural outfit (striped shirt, checked trousers, skin, hair, shoes,
// a fine value-noise) attached to the body.
#include "core/body/skeleton.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"

namespace tt::synth {

struct MannequinOptions {
  double voxel_m = 0.018;    // marching-tetrahedra grid step
  double blend_m = 0.03;     // smooth-union radius between parts
  double weight_softness_m = 0.012;  // softmax length of the skin weights
  BasePoseOptions pose;
};

/// Builds the mannequin around `skeleton` (needs root, back/thorax, neck, head, humeri, radii,
/// femurs, tibias, feet by role; tt::InputError naming the missing bone otherwise).
Subject build_mannequin(const body::Skeleton& skeleton, const MannequinOptions& o = {});

/// Gives a skinned body without a texture the mannequin's procedural outfit, region by the role
/// of each vertex's strongest bone (shirt, trousers, shoes, skin, hair), pattern in rest space.
void paint_by_roles(body::SkinnedModel& m);

}  // namespace tt::synth
