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
#include "core/capture/capture.hpp"
#include "core/hull/hull_field.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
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

/// An ellipsoid (centre, rotation, semi-axes).
struct Ellipsoid {
  Vector3d c;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vector3d a;
  bool hit(const Vector3d& o, const Vector3d& d) const {
    const Vector3d oc = c - o;
    const double t = oc.dot(d), rmax = a.maxCoeff();
    if (t < -rmax || (oc - t * d).squaredNorm() > rmax * rmax) return false;  // bounding sphere
    const Vector3d o2 = (R.transpose() * (o - c)).cwiseQuotient(a), d2 = (R.transpose() * d).cwiseQuotient(a);
    const double A = d2.squaredNorm(), B = o2.dot(d2), C = o2.squaredNorm() - 1;
    const double disc = B * B - A * C;
    return disc > 0 && (-B + std::sqrt(disc)) > 0;
  }
  bool contains(const Vector3d& x) const { return (R.transpose() * (x - c)).cwiseQuotient(a).squaredNorm() < 1.0; }
  Vector3d surface(double u, double v) const {  // u in [0, 2pi), v in [0, pi]
    return c + R * Vector3d(a.x() * std::cos(u) * std::sin(v), a.y() * std::sin(u) * std::sin(v), a.z() * std::cos(v));
  }
};

/// An ellipsoid around the segment p-q (a limb), reaching `extra` beyond both joints.
inline Ellipsoid limb(const Vector3d& p, const Vector3d& q, double rx, double ry, double extra) {
  Ellipsoid e;
  e.c = 0.5 * (p + q);
  e.R = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), (q - p).normalized()).toRotationMatrix();
  e.a = Vector3d(rx, ry, 0.5 * (q - p).norm() + extra);
  return e;
}

/// A standing, human-sized body (about 1.75 m, A-pose) as one connected union of ellipsoids,
/// feet at z = 0.
inline std::vector<Ellipsoid> body_parts() {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  std::vector<Ellipsoid> b = {
      {{0, 0, 1.22}, I, {0.17, 0.11, 0.30}},      // torso
      {{0, 0, 0.93}, I, {0.16, 0.11, 0.13}},      // pelvis
      {{0, 0.01, 1.64}, I, {0.08, 0.095, 0.115}},  // head
      {{0, 0, 1.50}, I, {0.05, 0.05, 0.08}},      // neck
  };
  for (double s : {1.0, -1.0}) {
    const Vector3d S(s * 0.19, 0, 1.42), E(s * 0.30, 0, 1.15), W(s * 0.37, 0, 0.92), H(s * 0.40, 0, 0.80);
    b.push_back({{s * 0.15, 0, 1.40}, I, {0.08, 0.07, 0.065}});  // shoulder
    b.push_back(limb(S, E, 0.048, 0.048, 0.04));                // upper arm
    b.push_back(limb(E, W, 0.04, 0.04, 0.035));                 // forearm
    b.push_back(limb(W, H, 0.026, 0.045, 0.02));                // hand
    const Vector3d hip(s * 0.09, 0, 0.88), knee(s * 0.09, 0, 0.48), ankle(s * 0.09, 0, 0.09);
    b.push_back(limb(hip, knee, 0.075, 0.075, 0.05));           // thigh
    b.push_back(limb(knee, ankle, 0.055, 0.055, 0.04));         // shin
    b.push_back({{s * 0.09, 0.05, 0.05}, I, {0.045, 0.11, 0.055}});  // foot
  }
  return b;
}

inline RayHit body_hit(const std::vector<Ellipsoid>& parts) {
  return [parts](const Vector3d& o, const Vector3d& d) {
    for (const auto& e : parts)
      if (e.hit(o, d)) return true;
    return false;
  };
}

/// Points on the union's surface (on one part, inside no other).
inline std::vector<Vector3d> body_surface_points(const std::vector<Ellipsoid>& parts, int per_part = 400) {
  std::vector<Vector3d> pts;
  const int n = static_cast<int>(std::sqrt(static_cast<double>(per_part)));
  for (size_t i = 0; i < parts.size(); ++i)
    for (int a = 0; a < n; ++a)
      for (int b = 1; b < n; ++b) {
        const Vector3d x = parts[i].surface(2 * M_PI * a / n, M_PI * b / n);
        bool covered = false;
        for (size_t j = 0; j < parts.size() && !covered; ++j) covered = j != i && parts[j].contains(x);
        if (!covered) pts.push_back(x);
      }
  return pts;
}

/// Exact mask restricted to the projection of a bounding box (faster for small subjects).
inline cv::Mat render_mask_in_box(const capture::Camera& cam, const Matrix4d& camera_from_object, const RayHit& hit,
                                  const Vector3d& lo, const Vector3d& hi) {
  const capture::Projector pr(cam, camera_from_object);
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int c = 0; c < 8; ++c) {
    const Vector3d x((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    Eigen::Vector2d uv;
    if (!pr.project(x, uv)) return render_mask(cam, camera_from_object, hit);
    u0 = std::min(u0, uv.x()); v0 = std::min(v0, uv.y()); u1 = std::max(u1, uv.x()); v1 = std::max(v1, uv.y());
  }
  const int x0 = std::max(0, static_cast<int>(u0) - 8), y0 = std::max(0, static_cast<int>(v0) - 8);
  const int x1 = std::min(cam.width, static_cast<int>(u1) + 9), y1 = std::min(cam.height, static_cast<int>(v1) + 9);
  cv::Mat m = cv::Mat::zeros(cam.height, cam.width, CV_8UC1);
  if (x1 <= x0 || y1 <= y0) return m;
  const Matrix4d object_from_camera = camera_from_object.inverse();
  const Vector3d o = object_from_camera.topRightCorner<3, 1>();
  const Eigen::Matrix3d R = object_from_camera.topLeftCorner<3, 3>();
  parallel_for(static_cast<size_t>(y0), static_cast<size_t>(y1), [&](size_t y) {
    auto* row = m.ptr<std::uint8_t>(static_cast<int>(y));
    for (int x = x0; x < x1; ++x) {
      const double yn = (static_cast<double>(y) - cam.K(1, 2)) / cam.K(1, 1);
      const double xn = (x - cam.K(0, 2) - cam.K(0, 1) * yn) / cam.K(0, 0);
      const Eigen::Vector2d u = capture::undistort_normalized(cam.distortion, Eigen::Vector2d(xn, yn));
      row[x] = hit(o, (R * Vector3d(u.x(), u.y(), 1.0)).normalized()) ? 255 : 0;
    }
  });
  return m;
}

/// The paper's rig (Sec. 4): a still body on a turntable stepping 12 degrees per frame, a side
/// camera and a high camera, 800x600. Masks are exact.
struct TurntableScene {
  std::vector<capture::Camera> cameras;
  std::vector<Matrix4d> table_to_world;
  std::vector<Ellipsoid> body = body_parts();
  std::vector<cv::Mat> masks;  // [camera * frames + frame]
  int frames = 0;
};

inline TurntableScene make_turntable_scene(int frames = 30, int w = 800, int h = 600) {
  TurntableScene s;
  s.frames = frames;
  s.cameras.push_back(look_at_camera("side", Vector3d(0.3, -3.4, 1.0), Vector3d(0, 0, 0.88), 760, w, h, {-0.05, 0.01, 0, 0, 0}));
  s.cameras.push_back(look_at_camera("high", Vector3d(-0.2, -2.0, 3.0), Vector3d(0, 0, 0.8), 640, w, h));
  for (int t = 0; t < frames; ++t) {
    Matrix4d T = Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(t * 12.0 * M_PI / 180, Vector3d::UnitZ()).toRotationMatrix();
    s.table_to_world.push_back(T);
  }
  const RayHit hit = body_hit(s.body);
  for (const auto& cam : s.cameras)
    for (int t = 0; t < frames; ++t)
      s.masks.push_back(render_mask_in_box(cam, cam.world_to_camera * s.table_to_world[static_cast<size_t>(t)], hit,
                                           Vector3d(-0.45, -0.2, -0.01), Vector3d(0.45, 0.2, 1.78)));
  return s;
}

/// The scene as a capture with its exact silhouettes (every camera, every frame).
inline void scene_capture(const TurntableScene& s, capture::Capture& cap, silhouette::SilhouetteSet& sils) {
  cap.cameras = s.cameras;
  for (int t = 0; t < s.frames; ++t) {
    cap.frames.push_back({t, s.table_to_world[static_cast<size_t>(t)]});
    sils.frames.push_back(t);
  }
  for (size_t c = 0; c < s.cameras.size(); ++c) {
    sils.cameras.push_back(static_cast<int>(c));
    sils.sources.push_back(silhouette::MaskSource::kMasks);
  }
  for (const cv::Mat& m : s.masks)
    sils.items.push_back(std::make_shared<const silhouette::Silhouette>(silhouette::Silhouette::from_mask(m)));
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
