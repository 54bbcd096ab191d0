#include "tests/ui/demo_fixture.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "core/body/default_skeleton.hpp"
#include "core/capture/capture.hpp"
#include "core/pipeline/project.hpp"
#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"
#include "ui/host.hpp"
#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace tt::test {

namespace fs = std::filesystem;

ScriptRun run_script(ui::Studio& studio, ui::Host& host, const std::string& script) {
  std::ostringstream out;
  ui::ScriptRunner r(studio, host, ui::parse_script(script, "test"), out);
  while (r.before_frame()) {
    studio.frame(r.capture_target());
    r.after_frame();
  }
  return {out.str(), r.failed(), r.error()};
}

body::SkinnedModel box_figure(const body::Skeleton& s) {
  body::SkinnedModel m;
  m.skeleton = s;
  const auto M = body::forward_kinematics(s, s.zero_pose());
  for (int b = 0; b < s.bone_count(); ++b) {
    const Eigen::Vector3d tip = s.bones[static_cast<size_t>(b)].tip;
    const double len = tip.norm();
    if (len < 0.02) continue;
    const std::string& n = s.bones[static_cast<size_t>(b)].name;
    const double half = (n == "back" || n == "thorax") ? 0.09 : (n == "head") ? 0.08 : 0.04;
    const Eigen::Vector3d d = tip / len;
    Eigen::Vector3d u = d.unitOrthogonal(), v = d.cross(u);
    const int base = static_cast<int>(m.rest.vertices.size());
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p = ((k & 1) ? tip : Eigen::Vector3d::Zero()) + ((k & 2) ? half : -half) * u +
                                ((k & 4) ? half : -half) * v;
      m.rest.vertices.push_back((M[static_cast<size_t>(b)] * p.homogeneous()).head<3>().cast<float>());
      m.weights.bone.push_back({b, -1, -1, -1});
      m.weights.weight.push_back({1.f, 0.f, 0.f, 0.f});
    }
    // Box faces (outward orientation does not matter for silhouettes).
    const int f[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                          {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
    for (const auto& t : f) m.rest.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
  m.rest.colors.assign(m.rest.vertices.size(), {210, 160, 130});
  return m;
}

DemoPaths make_demo(const fs::path& dir, int frames, int width, int height, const std::string& optimizer) {
  DemoPaths out{dir / "capture", {}};
  fs::create_directories(out.capture);
  const body::Skeleton sk = body::default_skeleton();
  const body::SkinnedModel fig = box_figure(sk);

  capture::Capture cap;
  cap.root = out.capture;
  const struct {
    const char* name;
    double azimuth_deg;
    capture::CameraRole role;
  } cams[] = {{"L", -35, capture::CameraRole::kReconstruct},
              {"R", 35, capture::CameraRole::kReconstruct},
              {"H", 180, capture::CameraRole::kHoldout}};
  for (const auto& c : cams) {
    capture::Camera cam;
    cam.name = c.name;
    cam.role = c.role;
    cam.width = width;
    cam.height = height;
    const double f = 0.9 * height;
    cam.K << f, 0, 0.5 * (width - 1), 0, f, 0.5 * (height - 1), 0, 0, 1;
    const double a = c.azimuth_deg * M_PI / 180;
    const Eigen::Vector3d eye(3.2 * std::sin(a), -3.2 * std::cos(a), 1.1), target(0, 0, 0.9);
    const Eigen::Vector3d fwd = (target - eye).normalized();
    const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d down = fwd.cross(right);
    Eigen::Matrix3d R;
    R << right.transpose(), down.transpose(), fwd.transpose();
    cam.world_to_camera.setIdentity();
    cam.world_to_camera.topLeftCorner<3, 3>() = R;
    cam.world_to_camera.topRightCorner<3, 1>() = -R * eye;
    cap.cameras.push_back(cam);
  }
  std::vector<Eigen::VectorXd> truth, tracked;
  for (int t = 0; t < frames; ++t) {
    capture::Frame fr;
    fr.index = t;
    fr.table_to_world.setIdentity();
    fr.table_to_world.topLeftCorner<3, 3>() = Eigen::AngleAxisd(t * 8.0 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cap.frames.push_back(fr);
    Eigen::VectorXd p = sk.zero_pose();
    const int hl = sk.dof_offset(sk.bone_index("humerus_l"));
    p[hl] += 4.0 * t;  // the left arm swings during the capture
    truth.push_back(p);
    Eigen::VectorXd q = p;
    q[sk.dof_offset(sk.bone_index("humerus_r"))] += 12.0;  // the "tracked" right arm is off
    tracked.push_back(q);
  }
  capture::write_capture_json(cap);
  {
    auto ctx = render::create_headless_context();
    render::CameraRenderer r;
    for (int t = 0; t < frames; ++t) {
      const geometry::Mesh posed = body::pose_mesh(fig, truth[static_cast<size_t>(t)]);
      render::GpuMesh gm(posed);
      for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c) {
        render::Framebuffer fb(width, height, 0);
        fb.clear(0.35f, 0.38f, 0.42f, 1.f);
        r.draw(gm, cap.cameras[static_cast<size_t>(c)], cap.camera_from_table(c, t), render::ShadeMode::kShadedColor);
        capture::write_image(cap, c, t, fb.read_bgr());
        fb.clear();
        r.draw(gm, cap.cameras[static_cast<size_t>(c)], cap.camera_from_table(c, t), render::ShadeMode::kSilhouette);
        capture::write_mask(cap, c, t, fb.read_mask());
      }
    }
  }
  const fs::path pd = pipeline::default_project_dir(out.capture);
  pipeline::ProjectSettings settings;
  settings.optimizer = track::parse_optimizer(optimizer);
  const pipeline::Project proj = pipeline::create_project(pd, out.capture, settings);
  out.project = proj.root;
  pipeline::save_skinned_model(proj.path("final"), fig);
  pipeline::save_poses(proj.path("final/poses.json"), sk, tracked);
  pipeline::save_placed_skeleton(proj.path("skeleton.json"), pipeline::PlacedSkeleton{sk, sk.zero_pose(), "auto"});
  return out;
}

}  // namespace tt::test
