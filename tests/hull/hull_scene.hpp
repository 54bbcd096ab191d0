#pragma once
// Analytic test scenes for the hull: cameras looking at a point, and exact silhouettes of
// shapes computed by casting each pixel's ray (through the inverse distortion) at the shape.
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"
#include "core/hull/hull_field.hpp"
#include "core/silhouette/silhouette.hpp"
#include "core/util/parallel.hpp"

namespace tt::test {

using Eigen::Matrix4d;
using Eigen::Vector3d;

/// A camera at `eye` looking at `target` (OpenCV axes: x right, y down, z forward).
inline capture::Camera look_at_camera(const std::string& name, const Vector3d& eye, const Vector3d& target, double f_px,
                                      int w = 640, int h = 480, std::vector<double> dist = {}) {
  capture::Camera cam;
  cam.name = name;
  cam.width = w;
  cam.height = h;
  cam.K << f_px, 0, (w - 1) / 2.0, 0, f_px, (h - 1) / 2.0, 0, 0, 1;
  cam.distortion = std::move(dist);
  const Vector3d z = (target - eye).normalized();
  Vector3d up = std::abs(z.z()) > 0.95 ? Vector3d::UnitY() : Vector3d::UnitZ();
  const Vector3d x = z.cross(up).normalized();  // right
  const Vector3d y = z.cross(x);                 // down
  Eigen::Matrix3d R;
  R.row(0) = x;
  R.row(1) = y;
  R.row(2) = z;
  cam.world_to_camera.setIdentity();
  cam.world_to_camera.topLeftCorner<3, 3>() = R;
  cam.world_to_camera.topRightCorner<3, 1>() = -R * eye;
  return cam;
}

/// Points spread evenly on a sphere (Fibonacci lattice).
inline std::vector<Vector3d> sphere_directions(int n) {
  std::vector<Vector3d> d;
  const double g = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    d.emplace_back(r * std::cos(g * i), r * std::sin(g * i), z);
  }
  return d;
}

/// hit(origin, unit direction) in the object frame: does the ray meet the shape (t > 0)?
using RayHit = std::function<bool(const Vector3d&, const Vector3d&)>;

/// Exact mask of a shape seen by cam; camera_from_object maps the shape's frame to the camera.
inline cv::Mat render_mask(const capture::Camera& cam, const Matrix4d& camera_from_object, const RayHit& hit) {
  cv::Mat m(cam.height, cam.width, CV_8UC1);
  const Matrix4d object_from_camera = camera_from_object.inverse();
  const Vector3d o = object_from_camera.topRightCorner<3, 1>();
  const Eigen::Matrix3d R = object_from_camera.topLeftCorner<3, 3>();
  parallel_for(0, static_cast<size_t>(cam.height), [&](size_t y) {
    auto* row = m.ptr<std::uint8_t>(static_cast<int>(y));
    for (int x = 0; x < cam.width; ++x) {
      const double yn = (static_cast<double>(y) - cam.K(1, 2)) / cam.K(1, 1);
      const double xn = (x - cam.K(0, 2) - cam.K(0, 1) * yn) / cam.K(0, 0);
      const Eigen::Vector2d u = capture::undistort_normalized(cam.distortion, Eigen::Vector2d(xn, yn));
      const Vector3d d = (R * Vector3d(u.x(), u.y(), 1.0)).normalized();
      row[x] = hit(o, d) ? 255 : 0;
    }
  });
  return m;
}

inline RayHit sphere_hit(const Vector3d& c, double r) {
  return [=](const Vector3d& o, const Vector3d& d) {
    const Vector3d oc = c - o;
    const double t = oc.dot(d);
    return t > 0 && (oc - t * d).squaredNorm() < r * r;
  };
}

inline RayHit box_hit(const Vector3d& lo, const Vector3d& hi) {
  return [=](const Vector3d& o, const Vector3d& d) {
    double t0 = 0, t1 = 1e30;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        if (o[a] < lo[a] || o[a] > hi[a]) return false;
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t0 < t1;
  };
}

/// Torus around the y axis through c (major radius R, tube radius r), by sphere tracing.
inline double torus_sdf(const Vector3d& p, double R, double r) {
  const double q = std::hypot(p.x(), p.z()) - R;
  return std::hypot(q, p.y()) - r;
}
inline RayHit torus_hit(const Vector3d& c, double R, double r) {
  return [=](const Vector3d& o, const Vector3d& d) {
    double t = std::max(0.0, (c - o).dot(d) - (R + r) * 1.01);
    const double t_end = (c - o).dot(d) + (R + r) * 1.01;
    for (int it = 0; it < 400 && t < t_end; ++it) {
      const double s = torus_sdf(o + t * d - c, R, r);
      if (s < 1e-7) return true;
      t += s;
    }
    return false;
  };
}

/// A view of the hull field from a camera and a shape.
inline hull::View make_view(const capture::Camera& cam, const Matrix4d& camera_from_piece, const RayHit& hit_in_piece) {
  hull::View v;
  v.camera = cam;
  v.camera_from_piece = camera_from_piece;
  v.silhouette = std::make_shared<const silhouette::Silhouette>(
      silhouette::Silhouette::from_mask(render_mask(cam, camera_from_piece, hit_in_piece)));
  return v;
}

}  // namespace tt::test
