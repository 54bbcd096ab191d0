#pragma once
// Small camera helpers for the studio's views: the orbit camera of the 3D viewport (a pinhole
// capture::Camera, so the same core renderer draws it), pixel <-> point at a given depth, and
// clipping of overlay segments against the near plane.
#include <optional>

#include <Eigen/Core>

#include "core/capture/camera.hpp"

namespace tt::ui {

/// Orbit camera around a target (world frame, z up): yaw about z, pitch above the horizon.
struct OrbitCamera {
  Eigen::Vector3d target = Eigen::Vector3d(0, 0, 0.9);
  double yaw_deg = -60, pitch_deg = 20, distance_m = 4.0, fov_y_deg = 45;

  Eigen::Vector3d eye() const;
  /// The view as a calibrated camera of the given size (OpenCV axes, no distortion).
  capture::Camera camera(int width, int height) const;
  void orbit(double dx_px, double dy_px);
  void pan(double dx_px, double dy_px, int height);
  void zoom(double wheel_steps);
};

/// Pixel (u, v) of camera `cam` back to the camera frame at depth z (undistorting).
Eigen::Vector3d unproject_at_depth(const capture::Camera& cam, const Eigen::Vector2d& uv, double z);

/// Moves point X (given in the frame of `camera_from_point`) so that its image moves by
/// (du, dv) pixels at unchanged depth; returns the new point in the same frame. nullopt when X is
/// behind the camera.
std::optional<Eigen::Vector3d> move_in_image_plane(const capture::Camera& cam, const Eigen::Matrix4d& camera_from_point,
                                                   const Eigen::Vector3d& X, const Eigen::Vector2d& target_uv);

/// Clips segment a-b (camera frame) to z >= near; false when nothing is left.
bool clip_near(Eigen::Vector3d& a, Eigen::Vector3d& b, double near_m);

}  // namespace tt::ui
