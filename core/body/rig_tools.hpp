#pragma once
// Small helpers shared by the rig loaders and automatic skinning.
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/body/skeleton.hpp"
#include "core/body/skinning.hpp"

namespace tt::body {

/// A skeleton from joint positions (table frame): bone b's frame at its rest pose is the table
/// frame's axes moved to heads[b] (T_b = translation heads[b] - heads[parent]), its freedoms
/// rz ry rx without limits (the root also tx ty tz first), tip = tails[b] - heads[b].
Skeleton skeleton_from_joints(const std::vector<std::string>& names, const std::vector<int>& parents,
                              const std::vector<Eigen::Vector3d>& heads, const std::vector<Eigen::Vector3d>& tails);

/// Stores the strongest kMaxInfluences of (weight, bone) at vertex k, renormalised so that the
/// stored floats sum to 1 (the largest absorbs the rounding). Non-positive weights are dropped;
/// an empty list leaves the vertex without influences.
void set_influences(SkinWeights& w, size_t k, std::vector<std::pair<double, int>> list);

/// Bone segments (joint, tip) in the table frame at pose θ.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bone_segments(const Skeleton& s, const Eigen::VectorXd& theta);

}  // namespace tt::body
