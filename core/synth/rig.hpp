#pragma once
// The synthetic rigs: three cameras around a turntable and its per-frame pose, in two layouts.
// standard (30 frames of 12°, 800x600):
//   L  side view, about 1 m up, 3 m from the table axis (reconstruct)
//   R  high view looking down about 40°, 90° around the table from L (reconstruct)
//   H  between them at head height (holdout)
// ring36 (36 frames of 10°, 1024x768):
//   L  1.4 m up, 2.6 m from the axis (reconstruct)
//   R  60° around from L, 2.0 m up looking down 25° (reconstruct)
//   H  between them, low (0.4 m up, looking up slightly), 2.8 m out (holdout)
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

enum class CameraLayout { kStandard, kRing36 };
CameraLayout parse_layout(const std::string& s);  // "standard" | "ring36"; InputError otherwise
std::string layout_name(CameraLayout l);

/// A layout's frame count, turntable step and image size.
struct LayoutDefaults {
  int frames = 30;
  double step_deg = 12.0;
  int width = 800, height = 600;
};
LayoutDefaults layout_defaults(CameraLayout l);

/// The three default cameras for images of width x height.
std::vector<capture::Camera> default_cameras(const AxisCylinder& subject_space, int width, int height,
                                             double margin = 0.05);

/// The three cameras of a layout (standard: default_cameras) for images of width x height.
std::vector<capture::Camera> layout_cameras(CameraLayout layout, const AxisCylinder& subject_space, int width,
                                            int height);

/// table_to_world_t = Rz(step_deg * t), t = 0..frames-1.
/// With offset_deg (one per frame), frame t turns by step_deg * t + offset_deg[t] instead.
std::vector<capture::Frame> turntable_frames(int frames, double step_deg, const std::vector<double>& offset_deg = {});

}  // namespace tt::synth
