#include "ui/view_math.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>

#include "core/render/gl_math.hpp"

namespace tt::ui {

namespace {
constexpr double kDeg = M_PI / 180.0;
}

Eigen::Vector3d OrbitCamera::eye() const {
  const double y = yaw_deg * kDeg, p = pitch_deg * kDeg;
  return target + distance_m * Eigen::Vector3d(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p));
}

capture::Camera OrbitCamera::camera(int width, int height) const {
  capture::Camera c;
  c.name = "viewport";
  c.width = width;
  c.height = height;
  const double f = 0.5 * height / std::tan(0.5 * fov_y_deg * kDeg);
  c.K << f, 0, 0.5 * (width - 1), 0, f, 0.5 * (height - 1), 0, 0, 1;
  // GLM's look-at (GL eye axes: x right, y up, looking down -z), turned into the capture
  // camera's OpenCV axes (y down, z forward) by negating its second and third rows.
  const Eigen::Vector3d e = eye();
  const glm::dmat4 gl = glm::lookAt(glm::dvec3(e.x(), e.y(), e.z()), glm::dvec3(target.x(), target.y(), target.z()),
                                    glm::dvec3(0, 0, 1));
  c.world_to_camera = Eigen::Vector4d(1, -1, -1, 1).asDiagonal() * render::from_glm(gl);
  return c;
}

void OrbitCamera::orbit(double dx, double dy) {
  yaw_deg -= 0.4 * dx;
  pitch_deg = std::clamp(pitch_deg + 0.4 * dy, -89.0, 89.0);
}

void OrbitCamera::pan(double dx, double dy, int height) {
  const capture::Camera c = camera(height, height);
  const double m_per_px = distance_m / c.K(0, 0);
  const Eigen::Matrix3d R = c.world_to_camera.topLeftCorner<3, 3>();
  target += (-dx * m_per_px) * R.row(0).transpose() + (-dy * m_per_px) * R.row(1).transpose();
}

void OrbitCamera::zoom(double steps) { distance_m = std::clamp(distance_m * std::pow(0.88, steps), 0.2, 100.0); }

Eigen::Vector3d unproject_at_depth(const capture::Camera& cam, const Eigen::Vector2d& uv, double z) {
  const double y = (uv.y() - cam.K(1, 2)) / cam.K(1, 1);
  const double x = (uv.x() - cam.K(0, 2) - cam.K(0, 1) * y) / cam.K(0, 0);
  const Eigen::Vector2d xn = capture::undistort_normalized(cam.distortion, Eigen::Vector2d(x, y));
  return Eigen::Vector3d(xn.x() * z, xn.y() * z, z);
}

std::optional<Eigen::Vector3d> move_in_image_plane(const capture::Camera& cam, const Eigen::Matrix4d& camera_from_point,
                                                   const Eigen::Vector3d& X, const Eigen::Vector2d& target_uv) {
  const Eigen::Vector3d Xc = (camera_from_point * X.homogeneous()).head<3>();
  if (Xc.z() <= 1e-6) return std::nullopt;
  const Eigen::Vector3d Yc = unproject_at_depth(cam, target_uv, Xc.z());
  return (camera_from_point.inverse() * Yc.homogeneous()).head<3>();
}

bool clip_near(Eigen::Vector3d& a, Eigen::Vector3d& b, double near_m) {
  if (a.z() < near_m && b.z() < near_m) return false;
  if (a.z() < near_m) a = b + (a - b) * ((b.z() - near_m) / (b.z() - a.z()));
  else if (b.z() < near_m) b = a + (b - a) * ((a.z() - near_m) / (a.z() - b.z()));
  return true;
}

}  // namespace tt::ui
