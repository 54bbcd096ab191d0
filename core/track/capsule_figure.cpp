#include "core/track/capsule_figure.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/geometry/iso_surface.hpp"
#include "core/util/parallel.hpp"

namespace tt::track {

namespace {
Eigen::Matrix4d translate(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return m;
}
body::Dof rot(int axis, double lo, double hi) { return {body::DofType::kRotation, axis, lo, hi}; }
body::Dof trans(int axis) { return {body::DofType::kTranslation, axis, -1.0, 1.0}; }

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// Capsule radius per bone (same order as capsule_skeleton()).
double bone_radius(const std::string& n) {
  if (n == "root") return 0.13;
  if (n == "back") return 0.12;
  if (n == "thorax") return 0.14;
  if (n == "head") return 0.09;
  if (n.rfind("humerus", 0) == 0) return 0.05;
  if (n.rfind("radius", 0) == 0) return 0.04;
  if (n.rfind("femur", 0) == 0) return 0.075;
  if (n.rfind("tibia", 0) == 0) return 0.055;
  return 0.04;  // foot
}
}  // namespace

body::Skeleton capsule_skeleton() {
  using body::Bone;
  body::Skeleton s;
  auto add = [&](const std::string& name, int parent, Eigen::Matrix4d off, std::vector<body::Dof> dofs,
                 Eigen::Vector3d tip) {
    Bone b;
    b.name = name;
    b.parent = parent;
    b.rest_offset = off;
    b.dofs = std::move(dofs);
    b.tip = tip;
    s.bones.push_back(b);
    return s.bone_count() - 1;
  };
  const int root = add("root", -1, translate(0, 0, 0.95),
                       {rot(0, -180, 180), rot(1, -180, 180), rot(2, -180, 180), trans(0), trans(1), trans(2)},
                       {0, 0, 0.1});
  const int back = add("back", root, translate(0, 0, 0.1), {rot(0, -20, 45), rot(1, -30, 30), rot(2, -30, 30)},
                       {0, 0, 0.22});
  const int thorax = add("thorax", back, translate(0, 0, 0.22), {rot(0, -20, 45), rot(1, -30, 30), rot(2, -30, 30)},
                         {0, 0, 0.25});
  add("head", thorax, translate(0, 0, 0.33), {}, {0, 0, 0.16});
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const std::string sfx = side == 0 ? "_l" : "_r";
    const Eigen::Vector3d arm = Eigen::Vector3d(sx * 0.11, 0, -0.27);
    const int hum = add("humerus" + sfx, thorax, translate(sx * 0.2, 0, 0.2), {rot(0, -60, 90), rot(2, -90, 90)}, arm);
    add("radius" + sfx, hum, translate(arm.x(), arm.y(), arm.z()), {rot(0, 0.01, 170)},
        Eigen::Vector3d(sx * 0.06, 0, -0.26));
    const int fem = add("femur" + sfx, root, translate(sx * 0.1, 0, -0.05), {rot(0, -160, 20), rot(2, -70, 60)},
                        {0, 0, -0.42});
    const int tib = add("tibia" + sfx, fem, translate(0, 0, -0.42), {rot(0, 0.01, 170)}, {0, 0, -0.4});
    add("foot" + sfx, tib, translate(0, 0, -0.4), {}, {0, -0.13, -0.03});
  }
  s.validate("capsule skeleton");
  return s;
}

body::SkinnedModel capsule_figure(double voxel_m) {
  body::SkinnedModel m;
  m.skeleton = capsule_skeleton();
  const auto& s = m.skeleton;
  const auto M = body::forward_kinematics(s, s.zero_pose());
  const auto origins = body::joint_positions(s, M);
  const auto tips = body::tip_positions(s, M);
  std::vector<double> radius;
  for (const auto& b : s.bones) radius.push_back(bone_radius(b.name));
  // Shoulder and hip bars make the torso wider than deep, so that twists show in silhouettes.
  struct Bar {
    Eigen::Vector3d a, b;
    double r;
  };
  const auto& Mt = M[s.bone_index("thorax")];
  const auto& Mr = M[s.bone_index("root")];
  const Bar bars[2] = {{(Mt * Eigen::Vector4d(-0.15, 0, 0.17, 1)).head<3>(), (Mt * Eigen::Vector4d(0.15, 0, 0.17, 1)).head<3>(), 0.075},
                       {(Mr * Eigen::Vector4d(-0.1, 0, 0.0, 1)).head<3>(), (Mr * Eigen::Vector4d(0.1, 0, 0.0, 1)).head<3>(), 0.11}};
  auto field = [&](const Eigen::Vector3d& p) {
    double best = 1e9;
    for (int b = 0; b < s.bone_count(); ++b) best = std::min(best, segment_distance(p, origins[b], tips[b]) - radius[b]);
    for (const auto& bar : bars) best = std::min(best, segment_distance(p, bar.a, bar.b) - bar.r);
    return best;
  };
  geometry::ScalarGrid g;
  const float vx = static_cast<float>(voxel_m);
  g.spec.origin = Eigen::Vector3f(-0.55f, -0.35f, -0.1f);
  g.spec.voxel = vx;
  g.spec.nx = static_cast<int>(std::ceil(1.1f / vx)) + 1;
  g.spec.ny = static_cast<int>(std::ceil(0.7f / vx)) + 1;
  g.spec.nz = static_cast<int>(std::ceil(2.0f / vx)) + 1;
  g.values.resize(static_cast<size_t>(g.spec.nx) * g.spec.ny * g.spec.nz);
  tt::parallel_for(0, g.spec.nz, [&](size_t k) {
    for (int j = 0; j < g.spec.ny; ++j)
      for (int i = 0; i < g.spec.nx; ++i)
        g.values[static_cast<size_t>(g.spec.index(i, j, static_cast<int>(k)))] =
            static_cast<float>(field(g.spec.point(i, j, static_cast<int>(k)).cast<double>()));
  });
  m.rest = geometry::extract_iso_surface(g);
  m.rest.normals = geometry::vertex_normals(m.rest);
  // Weights: Gaussian falloff of the surface distance to each bone, 4 strongest influences.
  const size_t n = m.rest.vertices.size();
  m.weights.bone.assign(n, {-1, -1, -1, -1});
  m.weights.weight.assign(n, {0.f, 0.f, 0.f, 0.f});
  for (size_t v = 0; v < n; ++v) {
    const Eigen::Vector3d p = m.rest.vertices[v].cast<double>();
    std::vector<std::pair<double, int>> d;
    for (int b = 0; b < s.bone_count(); ++b) d.push_back({segment_distance(p, origins[b], tips[b]) - radius[b], b});
    std::sort(d.begin(), d.end());
    double sum = 0;
    std::array<double, body::kMaxInfluences> w{};
    for (int i = 0; i < body::kMaxInfluences; ++i) {
      const double x = (d[i].first - d[0].first) / 0.03;
      w[i] = std::exp(-x * x);
      sum += w[i];
    }
    for (int i = 0; i < body::kMaxInfluences; ++i) {
      m.weights.bone[v][i] = d[i].second;
      m.weights.weight[v][i] = static_cast<float>(w[i] / sum);
    }
  }
  return m;
}

TrackInput capsule_rig(int frames, int width, int height, double step_deg, bool distorted) {
  TrackInput in;
  const double f = 0.75 * height * 3.6 / 1.9;  // the body fills ~75% of the image height
  auto look_at = [](const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
    const Eigen::Vector3d z = (target - eye).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d(0, 0, -1).cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix4d w2c = Eigen::Matrix4d::Identity();
    w2c.block<1, 3>(0, 0) = x.transpose();
    w2c.block<1, 3>(1, 0) = y.transpose();
    w2c.block<1, 3>(2, 0) = z.transpose();
    w2c.topRightCorner<3, 1>() = -w2c.topLeftCorner<3, 3>() * eye;
    return w2c;
  };
  const Eigen::Vector3d target(0, 0, 0.95);
  const double elev[2] = {0.0, 40.0 * M_PI / 180.0};
  const char* names[2] = {"side", "high"};
  for (int c = 0; c < 2; ++c) {
    capture::Camera cam;
    cam.name = names[c];
    cam.width = width;
    cam.height = height;
    cam.K << f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1;
    if (distorted) cam.distortion = {-0.08, 0.02, 0.0005, -0.0003, 0.0};
    const Eigen::Vector3d eye =
        target + 3.6 * Eigen::Vector3d(std::sin(c * M_PI / 2) * std::cos(elev[c]),
                                       -std::cos(c * M_PI / 2) * std::cos(elev[c]), std::sin(elev[c]));
    cam.world_to_camera = look_at(eye, target);
    in.cameras.push_back(cam);
    in.camera_indices.push_back(c);
  }
  for (int t = 0; t < frames; ++t) {
    capture::Frame fr;
    fr.index = t;
    fr.table_to_world.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(t * step_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    in.frames.push_back(fr);
  }
  in.masks.assign(frames, std::vector<cv::Mat>(2));
  return in;
}

std::vector<Eigen::VectorXd> wobble_poses(const body::Skeleton& s, int frames, double amp, double period) {
  std::vector<Eigen::VectorXd> poses;
  auto set = [&](Eigen::VectorXd& th, const std::string& bone, int local, double v) {
    const int b = s.bone_index(bone);
    if (b >= 0 && local < static_cast<int>(s.bones[b].dofs.size())) th[s.dof_offset(b) + local] = v;
  };
  for (int t = 0; t < frames; ++t) {
    Eigen::VectorXd th = s.zero_pose();
    const double a = 2 * M_PI * t / period;
    set(th, "back", 0, amp * 0.6 * std::sin(a));
    set(th, "back", 2, amp * 0.4 * std::sin(0.7 * a + 1));
    set(th, "thorax", 0, amp * 0.5 * std::sin(1.3 * a + 0.5));
    set(th, "thorax", 1, amp * 0.3 * std::cos(a));
    set(th, "humerus_l", 0, amp * std::sin(a + 0.3));
    set(th, "humerus_l", 1, amp * 0.8 * std::cos(1.1 * a));
    set(th, "humerus_r", 0, -amp * std::sin(0.9 * a));
    set(th, "humerus_r", 1, amp * 0.7 * std::sin(a + 2));
    set(th, "radius_l", 0, 8 + amp * 0.8 * (1 + std::sin(a)));
    set(th, "radius_r", 0, 6 + amp * 0.6 * (1 + std::cos(a)));
    set(th, "root", 2, amp * 0.3 * std::sin(a + 0.2));
    set(th, "root", 3, 0.004 * std::sin(a));
    set(th, "root", 4, 0.003 * std::cos(a));
    poses.push_back(s.clamp(th));
  }
  return poses;
}

void render_masks(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses, TrackInput& rig) {
  TrackInput tmp = rig;
  for (auto& fm : tmp.masks)
    for (int k = 0; k < tmp.view_count(); ++k) fm[k] = cv::Mat::zeros(tmp.camera(k).height, tmp.camera(k).width, CV_8UC1);
  const TrackProblem p(model, tmp, EnergyWeights{}, RenderBackend::kCpu);
  rig.masks.assign(poses.size(), std::vector<cv::Mat>(rig.view_count()));
  tt::parallel_for(0, poses.size(), [&](size_t t) {
    for (int k = 0; k < rig.view_count(); ++k) rig.masks[t][k] = p.model_mask(static_cast<int>(t), k, poses[t]);
  });
}

}  // namespace tt::track
