#pragma once
// Stand-in geometry for limbs the model lost: a limb carved away by a tracking error has no
// vertices left, so the silhouettes cannot pull its bone (Eq. 4 sees only the model's vertices)
// and its refinement piece (Eq. 7) is never made; it never comes back. A capsule skinned rigidly
// to the bone, where the bone runs outside the model's rest surface, gives both a handle.
#include <string>
#include <vector>

#include "core/body/skinning.hpp"

namespace tt::body {

struct LimbProxyOptions {
  double min_length_m = 0.12;      // bones shorter than this (the default skeleton's hips) get none
  double radius_fraction = 0.13;   // capsule radius as a share of the bone's length...
  double min_radius_m = 0.02;      // ...within these limits
  double max_radius_m = 0.05;
  /// Leaf bones whose name starts with one of these run on past their tip by leaf_extension of
  /// their length, narrowing to leaf_tip_taper of the radius: the default skeleton's forearms
  /// end at the wrist and carry the hand beyond it, to the fingertips at 1.7 (a hand is about
  /// 0.74 of a forearm: Winter, 0.108 against 0.146 of the stature).
  std::vector<std::string> extended_leaves = {"radius"};
  double leaf_extension = 1.7;
  double leaf_tip_taper = 0.7;
  int samples = 12;                // points along the bone tested against the model's surface
};

struct LimbProxy {
  int bone = -1;
  double from = 0;       // the capsule covers this share of the bone onwards (joint = 0, tip = 1)
  double radius_m = 0;
};

/// The limb bones of `model` posed by theta that run outside its surface so posed (a sample
/// point along the bone, its leaf extension included, is outside the closed parts of the mesh and
/// at least half the proxy's radius from it), each with the part it lacks. The test is made at a
/// pose the model was skinned at (its hull's own pose): the rest shape of a blended joint is
/// distorted by Eq. 2's inverse, and an upper arm there may lie beside its bone.
std::vector<LimbProxy> missing_limbs(const SkinnedModel& model, const Eigen::VectorXd& theta,
                                     const LimbProxyOptions& opt = {});

/// The model with a closed capsule per missing limb appended to its rest mesh (made in the
/// bone's frame, so at any pose it lies along the bone), every capsule vertex weighted 1 to its
/// bone. The model itself when no limb is missing.
SkinnedModel with_limb_proxies(const SkinnedModel& model, const std::vector<LimbProxy>& proxies,
                               const LimbProxyOptions& opt = {});

/// Names of the proxies' bones (for reports).
std::vector<std::string> proxy_bone_names(const Skeleton& s, const std::vector<LimbProxy>& proxies);

}  // namespace tt::body
