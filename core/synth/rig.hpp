#pragma once
// The synthetic rig: three cameras around a turntable and its per-frame pose.
//   L  side view, about 1 m up, 3 m from the table axis (reconstruct)
//   R  high view looking down about 40°, 90° around the table from L (reconstruct)
//   H  between them at head height (holdout)
// World frame: the table frame at frame 0 (z up along the table axis, z = 0 the table top).
// Focal lengths are chosen so that a vertical cylinder about the axis, holding the subject in
// every frame, projects inside every image with a margin: the whole body is always in view.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/capture/camera.hpp"
#include "core/capture/capture.hpp"

namespace tt::synth {

/// A vertical cylinder about the table axis (x = y = 0).
struct AxisCylinder {
  double radius = 0.7;
  double z_lo = 0.0, z_hi = 1.8;
};

/// World -> camera (OpenCV axes: x right, y down, z forward) for a camera at `eye` looking at
/// `target` with world `up` pointing up in the image.
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// The largest focal length (fx = fy, principal point at the image centre) for which every
/// point of the cylinder lies inside the image of `cam` with `margin` (fraction of the half-size).
double fit_focal(const capture::Camera& cam, const AxisCylinder& cyl, double margin);

/// The three default cameras for images of width x height.
std::vector<capture::Camera> default_cameras(const AxisCylinder& subject_space, int width, int height,
                                             double margin = 0.05);

/// table_to_world_t = Rz(step_deg * t), t = 0..frames-1.
std::vector<capture::Frame> turntable_frames(int frames, double step_deg);

}  // namespace tt::synth
