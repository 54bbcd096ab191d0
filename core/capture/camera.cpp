#include "core/capture/camera.hpp"

#include <Eigen/Dense>

namespace tt::capture {

bool Camera::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector3d Camera::center_world() const {
  const Eigen::Matrix3d R = world_to_camera.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = world_to_camera.topRightCorner<3, 1>();
  return -R.transpose() * t;
}

Eigen::Vector2d distort_normalized(const std::vector<double>& d, const Eigen::Vector2d& xn) {
  if (d.empty()) return xn;
  auto c = [&](size_t i) { return i < d.size() ? d[i] : 0.0; };
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + c(0) * r2 + c(1) * r4 + c(4) * r6) / (1 + c(5) * r2 + c(6) * r4 + c(7) * r6);
  const double xd = x * radial + 2 * c(2) * x * y + c(3) * (r2 + 2 * x * x) + c(8) * r2 + c(9) * r4;
  const double yd = y * radial + c(2) * (r2 + 2 * y * y) + 2 * c(3) * x * y + c(10) * r2 + c(11) * r4;
  return {xd, yd};
}

Eigen::Vector2d undistort_normalized(const std::vector<double>& d, const Eigen::Vector2d& xd) {
  if (d.empty()) return xd;
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d e = distort_normalized(d, x) - xd;
    if (e.norm() < 1e-12) break;
    // Numerical Jacobian: a few Newton steps converge much faster than fixed-point iteration.
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort_normalized(d, x + Eigen::Vector2d(h, 0)) - distort_normalized(d, x)) / h;
    J.col(1) = (distort_normalized(d, x + Eigen::Vector2d(0, h)) - distort_normalized(d, x)) / h;
    x -= J.partialPivLu().solve(e);
  }
  return x;
}

bool project_camera_point(const Camera& cam, const Eigen::Vector3d& Xc, Eigen::Vector2d& uv) {
  if (Xc.z() <= 1e-6) return false;
  Eigen::Vector2d xn(Xc.x() / Xc.z(), Xc.y() / Xc.z());
  if (!cam.distortion.empty()) xn = distort_normalized(cam.distortion, xn);
  uv.x() = cam.K(0, 0) * xn.x() + cam.K(0, 1) * xn.y() + cam.K(0, 2);
  uv.y() = cam.K(1, 1) * xn.y() + cam.K(1, 2);
  return true;
}

Projector::Projector(const Camera& cam, const Eigen::Matrix4d& camera_from_point)
    : P(camera_from_point.topRows<3>()),
      fx(cam.K(0, 0)), fy(cam.K(1, 1)), cx(cam.K(0, 2)), cy(cam.K(1, 2)), skew(cam.K(0, 1)),
      dist(cam.distortion), distorted(cam.has_distortion()), width(cam.width), height(cam.height) {}

bool Projector::project(const Eigen::Vector3d& X, Eigen::Vector2d& uv) const {
  const Eigen::Vector3d c = P.leftCols<3>() * X + P.col(3);
  if (c.z() <= 1e-6) return false;
  Eigen::Vector2d xn(c.x() / c.z(), c.y() / c.z());
  if (distorted) xn = distort_normalized(dist, xn);
  uv.x() = fx * xn.x() + skew * xn.y() + cx;
  uv.y() = fy * xn.y() + cy;
  return true;
}

}  // namespace tt::capture
