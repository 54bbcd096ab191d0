#include "core/synth/rig.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace tt::synth {

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();  // right
  const Eigen::Vector3d y = z.cross(x);                 // down
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = x.transpose();
  m.block<1, 3>(1, 0) = y.transpose();
  m.block<1, 3>(2, 0) = z.transpose();
  m.topRightCorner<3, 1>() = -m.topLeftCorner<3, 3>() * eye;
  return m;
}

double fit_focal(const capture::Camera& cam, const AxisCylinder& cyl, double margin) {
  const double half_w = 0.5 * cam.width * (1.0 - margin), half_h = 0.5 * cam.height * (1.0 - margin);
  double f = 1e12;
  const int around = 96, levels = 9;
  for (int l = 0; l < levels; ++l) {
    const double z = cyl.z_lo + (cyl.z_hi - cyl.z_lo) * l / (levels - 1);
    for (int a = 0; a < around; ++a) {
      const double phi = 2.0 * M_PI * a / around;
      const Eigen::Vector4d X(cyl.radius * std::cos(phi), cyl.radius * std::sin(phi), z, 1.0);
      const Eigen::Vector4d Xc = cam.world_to_camera * X;
      if (Xc.z() <= 1e-3) continue;
      const double xn = std::abs(Xc.x() / Xc.z()), yn = std::abs(Xc.y() / Xc.z());
      if (xn > 1e-9) f = std::min(f, half_w / xn);
      if (yn > 1e-9) f = std::min(f, half_h / yn);
    }
  }
  return f;
}

std::vector<capture::Camera> default_cameras(const AxisCylinder& cyl, int width, int height, double margin) {
  const Eigen::Vector3d target(0, 0, 0.5 * (cyl.z_lo + cyl.z_hi));
  struct Spec {
    const char* name;
    capture::CameraRole role;
    double azimuth_deg, distance_m, height_m;  // horizontal distance from the axis, height above the table
  };
  const double down_r = std::tan(40.0 * M_PI / 180.0);
  const Spec specs[] = {
      {"L", capture::CameraRole::kReconstruct, -90.0, 3.0, 1.0},
      {"R", capture::CameraRole::kReconstruct, 0.0, 2.6, target.z() + 2.6 * down_r},  // 40° down at the centre
      {"H", capture::CameraRole::kHoldout, -45.0, 3.2, 1.7},
  };
  std::vector<capture::Camera> cams;
  for (const Spec& s : specs) {
    capture::Camera c;
    c.name = s.name;
    c.role = s.role;
    c.width = width;
    c.height = height;
    const double a = s.azimuth_deg * M_PI / 180.0;
    const Eigen::Vector3d eye(s.distance_m * std::cos(a), s.distance_m * std::sin(a), s.height_m);
    c.world_to_camera = look_at(eye, target);
    c.K = Eigen::Matrix3d::Identity();
    const double f = fit_focal(c, cyl, margin);
    c.K(0, 0) = c.K(1, 1) = f;
    c.K(0, 2) = 0.5 * (width - 1);
    c.K(1, 2) = 0.5 * (height - 1);
    cams.push_back(c);
  }
  return cams;
}

std::vector<capture::Frame> turntable_frames(int frames, double step_deg) {
  std::vector<capture::Frame> out;
  for (int t = 0; t < frames; ++t) {
    capture::Frame f;
    f.index = t;
    f.table_to_world.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(step_deg * t * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(f);
  }
  return out;
}

}  // namespace tt::synth
