#include "core/synth/rig.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/util/error.hpp"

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

namespace {

/// One camera of a layout: where it stands and where it looks (a point on the table axis).
struct CameraSpec {
  const char* name;
  capture::CameraRole role;
  double azimuth_deg, distance_m, height_m;  // horizontal distance from the axis, height above the table
  double target_z;                           // the point on the axis it looks at
  double margin;                             // fit_focal's margin
};

capture::Camera make_camera(const CameraSpec& s, const AxisCylinder& cyl, int width, int height) {
  capture::Camera c;
  c.name = s.name;
  c.role = s.role;
  c.width = width;
  c.height = height;
  const double a = s.azimuth_deg * M_PI / 180.0;
  const Eigen::Vector3d eye(s.distance_m * std::cos(a), s.distance_m * std::sin(a), s.height_m);
  c.world_to_camera = look_at(eye, Eigen::Vector3d(0, 0, s.target_z));
  c.K = Eigen::Matrix3d::Identity();
  const double f = fit_focal(c, cyl, s.margin);
  c.K(0, 0) = c.K(1, 1) = f;
  c.K(0, 2) = 0.5 * (width - 1);
  c.K(1, 2) = 0.5 * (height - 1);
  return c;
}

}  // namespace

CameraLayout parse_layout(const std::string& s) {
  if (s == "standard") return CameraLayout::kStandard;
  if (s == "ring36") return CameraLayout::kRing36;
  input_error("--layout: unknown layout '" + s + "' (expected standard or ring36)");
}

std::string layout_name(CameraLayout l) { return l == CameraLayout::kRing36 ? "ring36" : "standard"; }

LayoutDefaults layout_defaults(CameraLayout l) {
  if (l == CameraLayout::kRing36) return {36, 10.0, 1024, 768};
  return {};
}

std::vector<capture::Camera> default_cameras(const AxisCylinder& cyl, int width, int height, double margin) {
  const double mid = 0.5 * (cyl.z_lo + cyl.z_hi);
  const double down_r = std::tan(40.0 * M_PI / 180.0);
  const CameraSpec specs[] = {
      {"L", capture::CameraRole::kReconstruct, -90.0, 3.0, 1.0, mid, margin},
      {"R", capture::CameraRole::kReconstruct, 0.0, 2.6, mid + 2.6 * down_r, mid, margin},  // 40° down at the centre
      {"H", capture::CameraRole::kHoldout, -45.0, 3.2, 1.7, mid, margin},
  };
  std::vector<capture::Camera> cams;
  for (const CameraSpec& s : specs) cams.push_back(make_camera(s, cyl, width, height));
  return cams;
}

std::vector<capture::Camera> layout_cameras(CameraLayout layout, const AxisCylinder& cyl, int width, int height) {
  if (layout == CameraLayout::kStandard) return default_cameras(cyl, width, height);
  // ring36: other heights, distances and margins (so other focal lengths) than standard.
  const double mid = 0.5 * (cyl.z_lo + cyl.z_hi);
  const double r_dist = 2.4, r_height = 2.0, r_down = std::tan(25.0 * M_PI / 180.0);
  const CameraSpec specs[] = {
      {"L", capture::CameraRole::kReconstruct, -90.0, 2.6, 1.4, mid, 0.08},
      {"R", capture::CameraRole::kReconstruct, -30.0, r_dist, r_height, r_height - r_dist * r_down, 0.05},  // 25° down
      {"H", capture::CameraRole::kHoldout, -60.0, 2.8, 0.4, mid, 0.12},  // low, looking up at the centre
  };
  std::vector<capture::Camera> cams;
  for (const CameraSpec& s : specs) cams.push_back(make_camera(s, cyl, width, height));
  return cams;
}

std::vector<capture::Frame> turntable_frames(int frames, double step_deg, const std::vector<double>& offset_deg) {
  std::vector<capture::Frame> out;
  for (int t = 0; t < frames; ++t) {
    capture::Frame f;
    f.index = t;
    const double deg = step_deg * t + (offset_deg.empty() ? 0.0 : offset_deg.at(static_cast<size_t>(t)));
    f.table_to_world.topLeftCorner<3, 3>() = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(f);
  }
  return out;
}

}  // namespace tt::synth
