#pragma once
// A small textured, skinned subject for the texture and export tests (until the synthetic
// mannequin exists): a 7-bone skeleton, a closed body meshed by marching tetrahedra from a
// smooth union of capsules, distance-based skin weights, a procedural albedo (vertex colours
// of the rest shape), a wobble per frame and a turntable capture rendered from it with the
// GL camera renderer (unshaded vertex colours, so the ground truth is view independent).
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/geometry/iso_surface.hpp"
#include "core/geometry/mesh.hpp"
#include "core/render/renderer.hpp"

namespace tt::test {

inline Eigen::Matrix4d translate(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() << x, y, z;
  return m;
}

inline body::Skeleton fixture_skeleton() {
  using body::Dof;
  using body::DofType;
  auto rot = [](int axis) { return Dof{DofType::kRotation, axis, -90, 90}; };
  auto tr = [](int axis) { return Dof{DofType::kTranslation, axis, -1, 1}; };
  body::Skeleton s;
  auto add = [&](const char* name, int parent, Eigen::Matrix4d off, std::vector<Dof> dofs, Eigen::Vector3d tip) {
    body::Bone b;
    b.name = name;
    b.parent = parent;
    b.rest_offset = off;
    b.dofs = std::move(dofs);
    b.tip = tip;
    s.bones.push_back(b);
  };
  Eigen::Matrix4d tilted = translate(0, 0, 0.95);
  tilted.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // a non-trivial T_b rotation
  add("pelvis", -1, tilted, {tr(0), tr(1), tr(2), rot(2), rot(0), rot(1)}, {0, 0, 0.1});
  add("spine", 0, translate(0, 0, 0.1), {rot(0), rot(1)}, {0, 0, 0.42});
  add("head", 1, translate(0, 0, 0.52), {rot(0)}, {0, 0, 0.2});
  add("arm_l", 1, translate(0.24, 0, 0.4), {rot(1), rot(0)}, {0.16, 0, -0.5});
  add("arm_r", 1, translate(-0.24, 0, 0.4), {rot(1), rot(0)}, {-0.16, 0, -0.5});
  add("leg_l", 0, translate(0.1, 0, 0), {rot(0)}, {0.02, 0, -0.88});
  add("leg_r", 0, translate(-0.1, 0, 0), {rot(0)}, {-0.02, 0, -0.88});
  return s;
}

/// Bone segments (start, end, radius) in the table frame at rest.
struct Segment {
  Eigen::Vector3d a, b;
  double r;
};
inline std::vector<Segment> fixture_segments(const body::Skeleton& s) {
  const auto M = body::forward_kinematics(s, s.zero_pose());
  const double radius[7] = {0.15, 0.16, 0.11, 0.055, 0.055, 0.075, 0.075};
  std::vector<Segment> seg;
  for (int b = 0; b < s.bone_count(); ++b) {
    const Eigen::Vector3d a = M[b].topRightCorner<3, 1>();
    const Eigen::Vector3d e = (M[b] * s.bones[b].tip.homogeneous()).head<3>();
    seg.push_back({b == 2 ? e : a, e, radius[b]});  // the head is a sphere at its tip
  }
  return seg;
}

inline double segment_distance(const Eigen::Vector3d& p, const Segment& s) {
  const Eigen::Vector3d ab = s.b - s.a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - s.a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (s.a + t * ab - p).norm();
}

/// Procedural albedo (RGB 0..255) of a rest-shape point: smooth colour waves plus a soft checker.
inline std::array<std::uint8_t, 3> fixture_albedo(const Eigen::Vector3f& p) {
  // A soft checker (10 cm x 12 cm cells): seams and blur would show on it.
  const double checker = std::tanh(3.0 * std::sin(2.0 * M_PI * p.z() / 0.1)) * std::tanh(3.0 * std::sin(2.0 * M_PI * (p.x() + p.y()) / 0.12));
  const double r = 0.5 + 0.3 * std::sin(7.0 * p.z() + 1.0) + 0.15 * checker;
  const double g = 0.5 + 0.25 * std::sin(6.0 * p.x() + 5.0 * p.y()) * std::cos(2.0 * p.z());
  const double b = 0.5 + 0.25 * std::cos(4.0 * p.z() - 5.0 * p.x() + 3.0 * p.y()) - 0.15 * checker;
  auto q = [](double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0), 0L, 255L)); };
  return {q(r), q(g), q(b)};  // mesh colours are RGB
}

/// The subject: skinned model with vertex colours; voxel_m sets the mesh density
/// (0.015 m gives about 30k triangles).
inline body::SkinnedModel fixture_model(double voxel_m = 0.015) {
  body::SkinnedModel m;
  m.skeleton = fixture_skeleton();
  const auto seg = fixture_segments(m.skeleton);
  geometry::ScalarGrid grid;
  grid.spec.voxel = static_cast<float>(voxel_m);
  grid.spec.origin = Eigen::Vector3f(-0.55f, -0.3f, -0.05f);
  grid.spec.nx = static_cast<int>(1.1 / voxel_m) + 2;
  grid.spec.ny = static_cast<int>(0.6 / voxel_m) + 2;
  grid.spec.nz = static_cast<int>(1.95 / voxel_m) + 2;
  grid.values.resize(static_cast<size_t>(grid.spec.nx) * grid.spec.ny * grid.spec.nz);
  const double k = 0.04;  // smooth-union radius
  for (int z = 0; z < grid.spec.nz; ++z)
    for (int y = 0; y < grid.spec.ny; ++y)
      for (int x = 0; x < grid.spec.nx; ++x) {
        const Eigen::Vector3d p = grid.spec.point(x, y, z).cast<double>();
        double acc = 0;
        for (const auto& s : seg) acc += std::exp(-(segment_distance(p, s) - s.r) / k);
        grid.values[static_cast<size_t>(grid.spec.index(x, y, z))] = static_cast<float>(-k * std::log(acc));
      }
  m.rest = geometry::largest_component(geometry::extract_iso_surface(grid));
  m.rest.normals = geometry::vertex_normals(m.rest);
  m.rest.colors.resize(m.rest.vertices.size());
  m.weights.bone.resize(m.rest.vertices.size());
  m.weights.weight.resize(m.rest.vertices.size());
  for (size_t i = 0; i < m.rest.vertices.size(); ++i) {
    m.rest.colors[i] = fixture_albedo(m.rest.vertices[i]);
    const Eigen::Vector3d p = m.rest.vertices[i].cast<double>();
    std::vector<std::pair<double, int>> d;
    for (int b = 0; b < static_cast<int>(seg.size()); ++b) d.emplace_back(segment_distance(p, seg[b]) - seg[b].r, b);
    std::sort(d.begin(), d.end());
    const double w0 = 1.0, w1 = std::exp(-(d[1].first - d[0].first) / 0.02);
    m.weights.bone[i] = {d[0].second, d[1].second, -1, -1};
    m.weights.weight[i] = {static_cast<float>(w0 / (w0 + w1)), static_cast<float>(w1 / (w0 + w1)), 0.f, 0.f};
  }
  return m;
}

/// A wobbling pose per frame (root sway and translation, arms and legs swinging).
inline std::vector<Eigen::VectorXd> fixture_poses(const body::Skeleton& s, int frames) {
  std::vector<Eigen::VectorXd> poses;
  for (int t = 0; t < frames; ++t) {
    Eigen::VectorXd th = s.zero_pose();
    th[0] = 0.01 * std::sin(0.9 * t);
    th[1] = 0.01 * std::cos(0.7 * t);
    th[4] = 3.0 * std::sin(0.8 * t);                                // pelvis rx
    th[s.dof_offset(1)] = 4.0 * std::sin(0.6 * t + 1);             // spine rx
    th[s.dof_offset(3)] = 8.0 * std::sin(0.7 * t);                 // arm_l ry
    th[s.dof_offset(4) + 1] = 10.0 * std::sin(0.5 * t + 2);        // arm_r rx
    th[s.dof_offset(5)] = 6.0 * std::sin(0.4 * t);                 // leg_l rx
    poses.push_back(th);
  }
  return poses;
}

inline capture::Camera look_at_camera(const std::string& name, capture::CameraRole role, const Eigen::Vector3d& eye,
                                      const Eigen::Vector3d& target, int w = 400, int h = 300, double f = 330) {
  capture::Camera c;
  c.name = name;
  c.role = role;
  c.width = w;
  c.height = h;
  c.K << f, 0, (w - 1) / 2.0, 0, f, (h - 1) / 2.0, 0, 0, 1;
  const Eigen::Vector3d fw = (target - eye).normalized();
  const Eigen::Vector3d right = fw.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = fw.cross(right);
  Eigen::Matrix3d R;
  R.row(0) = right;
  R.row(1) = down;
  R.row(2) = fw;
  c.world_to_camera.setIdentity();
  c.world_to_camera.topLeftCorner<3, 3>() = R;
  c.world_to_camera.topRightCorner<3, 1>() = -R * eye;
  return c;
}

/// Turntable capture: two reconstruct cameras, one holdout; the table turns 360/frames per frame.
inline capture::Capture fixture_capture(int frames) {
  capture::Capture cap;
  auto at = [](double az_deg, double dist, double height) {
    const double a = az_deg * M_PI / 180.0;
    return Eigen::Vector3d(dist * std::cos(a), dist * std::sin(a), height);
  };
  const Eigen::Vector3d target(0, 0, 0.95);
  cap.cameras.push_back(look_at_camera("low", capture::CameraRole::kReconstruct, at(0, 3.0, 0.7), target));
  cap.cameras.push_back(look_at_camera("high", capture::CameraRole::kReconstruct, at(40, 3.0, 2.2), target));
  cap.cameras.push_back(look_at_camera("holdout", capture::CameraRole::kHoldout, at(105, 3.2, 1.4), target));
  for (int t = 0; t < frames; ++t) {
    capture::Frame f;
    f.index = t;
    f.table_to_world.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(2.0 * M_PI * t / frames, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cap.frames.push_back(f);
  }
  return cap;
}

/// Renders the subject posed by poses[t] into camera c at frame t (needs a current GL context):
/// BGR image and mask.
inline void render_fixture_view(const body::SkinnedModel& model, const Eigen::VectorXd& pose, const capture::Capture& cap,
                                int c, int t, cv::Mat& bgr, cv::Mat& mask) {
  const geometry::Mesh posed = body::pose_mesh(model, pose);
  const capture::Camera& cam = cap.cameras[c];
  render::Framebuffer fb(cam.width, cam.height);
  fb.clear();
  render::CameraRenderer r;
  render::GpuMesh g(posed);
  r.draw(g, cam, cap.camera_from_table(c, t), render::ShadeMode::kVertexColor);
  bgr = fb.read_bgr();
  fb.clear();
  r.draw(g, cam, cap.camera_from_table(c, t), render::ShadeMode::kSilhouette);
  mask = fb.read_mask();
}

}  // namespace tt::test
