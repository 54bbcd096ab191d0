#pragma once
// A calibrated camera of a capture (CAPTURE_FORMAT.md) and the projection
//   x ~ K [I|0] world_to_camera table_to_world X, then OpenCV's distortion model.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tt::capture {

enum class CameraRole { kReconstruct, kHoldout };

struct Camera {
  std::string name;
  CameraRole role = CameraRole::kReconstruct;
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;  // 0, 4, 5, 8 or 12 OpenCV coefficients
  Eigen::Matrix4d world_to_camera = Eigen::Matrix4d::Identity();

  bool is_holdout() const { return role == CameraRole::kHoldout; }
  bool has_distortion() const;
  /// Camera centre in world coordinates.
  Eigen::Vector3d center_world() const;
};

/// Distorts normalised image coordinates (x/z, y/z) with OpenCV's model (k1 k2 p1 p2 [k3 [k4 k5 k6
/// [s1 s2 s3 s4]]]); identity when no coefficients are given.
Eigen::Vector2d distort_normalized(const std::vector<double>& d, const Eigen::Vector2d& xn);

/// Inverse of distort_normalized by fixed-point iteration (as cv::undistortPoints).
Eigen::Vector2d undistort_normalized(const std::vector<double>& d, const Eigen::Vector2d& xd);

/// Projects a point given in the camera frame to pixels (u right, v down). Returns false when
/// the point is behind the camera (z <= 1e-6).
bool project_camera_point(const Camera& cam, const Eigen::Vector3d& Xc, Eigen::Vector2d& uv);

/// A fast projector for many points: table (or bone) frame -> pixels through a fixed 4x4
/// (camera_from_point) and the camera's K and distortion.
struct Projector {
  Eigen::Matrix<double, 3, 4> P;  // [R|t] from point frame to camera frame
  double fx, fy, cx, cy, skew;
  std::vector<double> dist;
  bool distorted = false;
  int width = 0, height = 0;

  Projector() = default;
  Projector(const Camera& cam, const Eigen::Matrix4d& camera_from_point);
  /// Returns false when behind the camera.
  bool project(const Eigen::Vector3d& X, Eigen::Vector2d& uv) const;
  /// Depth of X along the optical axis.
  double depth(const Eigen::Vector3d& X) const { return P.row(2).head<3>().dot(X) + P(2, 3); }
};

}  // namespace tt::capture
