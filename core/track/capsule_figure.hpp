#pragma once
// A small articulated test subject for tracking tests and benchmarks, independent of the other
// rooms' generators: a Table-1-like skeleton (24 freedoms, limits), a closed capsule-union mesh
// (marching tetrahedra), skin weights by distance to the bones, a two-camera turntable rig
// (a side and a raised view, as in the paper's synthetic sequence) and silhouettes drawn with
// the CPU rasteriser from known poses.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/track/track_problem.hpp"

namespace tt::track {

/// Skeleton: root (rx ry rz tx ty tz), back, thorax (rx ry rz), head, humerus_l/r (rx rz),
/// radius_l/r (rx), femur_l/r (rx rz), tibia_l/r (rx), foot_l/r. Pelvis at 0.95 m.
body::Skeleton capsule_skeleton();

/// The capsule body meshed at `voxel_m` with weights by distance (up to 4 bones per vertex).
body::SkinnedModel capsule_figure(double voxel_m = 0.02);

/// Turntable rig: frames rotating by step_deg about z, a level camera in front and a camera
/// 90° around and raised 40°, both width x height, 3.6 m away, the body filling ~75% of the
/// image height, with mild radial distortion when distorted is true.
TrackInput capsule_rig(int frames, int width, int height, double step_deg = 12.0, bool distorted = false);

/// A smooth "wobble" of amplitude amp_deg on back, thorax and arms plus a few mm of root sway,
/// one period every period_frames (frame 0 is not the rest pose).
std::vector<Eigen::VectorXd> wobble_poses(const body::Skeleton& s, int frames, double amp_deg, double period_frames = 30);

/// Fills rig.masks with the model's silhouettes at the given poses (CPU rasteriser).
void render_masks(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses, TrackInput& rig);

}  // namespace tt::track
