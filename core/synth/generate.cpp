// The generator: pose every frame, place the cameras, write ground truth, render, write images
// and masks, and write capture.json last.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"
#include "core/synth/noise.hpp"
#include "core/synth/random.hpp"
#include "core/synth/rig.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "core/util/parallel.hpp"

namespace tt::synth {

namespace {

constexpr const char* kProgram = "turntable synth";
constexpr const char* kMarker = ".synth-incomplete";

std::string frame_file(const char* prefix, int t, const char* ext) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%04d%s", prefix, t, ext);
  return buf;
}

/// Makes `out` ready: a new or empty folder, or a previous synthetic capture (whose capture.json
/// is removed first, so that the folder is never complete-looking while it is rewritten).
void prepare_folder(const fs::path& out) {
  if (out.empty()) input_error("--out: no output folder given");
  if (fs::exists(out) && !fs::is_directory(out)) input_error(out.string() + ": exists and is not a folder");
  if (fs::exists(out) && !fs::is_empty(out)) {
    bool ours = fs::exists(out / kMarker);
    if (!ours && fs::exists(out / "capture.json")) {
      try {
        const nlohmann::json j = read_json(out / "capture.json");
        ours = j.contains("generator") && j["generator"].value("program", "") == kProgram;
      } catch (const InputError&) {
        ours = false;
      }
    }
    if (!ours)
      input_error(out.string() + ": exists and is not a synthetic capture (choose a new or empty folder)");
    fs::remove(out / "capture.json");
    for (const char* sub : {"images", "masks", "background", "ground_truth"}) fs::remove_all(out / sub);
  }
  fs::create_directories(out);
  write_file_atomic(out / kMarker, "turntable synth is writing this capture\n");
}

void check_options(const SynthOptions& o) {
  if (o.frames < 1 || o.frames > 100000) input_error("--frames: must be between 1 and 100000");
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    input_error("--size: width and height must be between 16 and 8192");
  if (!std::isfinite(o.step_deg)) input_error("step_deg: not a number");
}

nlohmann::json cameras_json(const capture::Capture& cap) { return capture::capture_to_json(cap)["cameras"]; }

}  // namespace

NoiseKind parse_noise(const std::string& s) {
  if (s == "none") return NoiseKind::kNone;
  if (s == "realistic") return NoiseKind::kRealistic;
  input_error("--noise: unknown value '" + s + "' (expected none or realistic)");
}

std::string noise_name(NoiseKind n) { return n == NoiseKind::kRealistic ? "realistic" : "none"; }

void parse_size(const std::string& s, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w <= 0 || h <= 0)
    input_error("--size: expected WIDTHxHEIGHT such as 800x600, got '" + s + "'");
  width = w;
  height = h;
}

nlohmann::json SynthResult::to_json() const {
  return {{"folder", folder.string()}, {"subject", subject},     {"motion", motion},
          {"noise", noise},            {"frames", frames},       {"cameras", cameras},
          {"vertices", vertices},      {"triangles", triangles}, {"seconds", seconds},
          {"phases_s", {{"pose", pose_s}, {"ground_truth", ground_truth_s}, {"render", render_s}, {"write", write_s}}}};
}

SynthResult generate(const SynthOptions& o, const Subject& subj, const fs::path& out, const JobContext& ctx) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  SynthResult r;
  check_options(o);
  const body::SkinnedModel& model = subj.model;
  if (model.rest.triangles.empty()) input_error(subj.name + ": the subject has no triangles");
  if (model.weights.size() != model.rest.vertices.size()) input_error(subj.name + ": weights do not match the mesh");
  const int N = o.frames;

  // Motion and posed vertices (Eq. 1, Eq. 2) for every frame.
  ctx.report(0.01, "synth", "posing " + std::to_string(N) + " frames");
  const std::vector<Eigen::VectorXd> poses = make_motion(subj, o.motion, N, o.seed);
  prepare_folder(out);
  std::vector<std::vector<geometry::Vec3f>> verts(static_cast<size_t>(N));
  for (int t = 0; t < N; ++t) {
    ctx.check_stop();
    const auto H = body::skinning_transforms(model.skeleton, body::forward_kinematics(model.skeleton, poses[t]));
    verts[static_cast<size_t>(t)] = body::skin_vertices(model.rest.vertices, model.weights, H);
  }

  r.pose_s = since(t_start);
  // The space the subject sweeps on the turntable, and the cameras that see all of it.
  AxisCylinder cyl{0.0, 1e30, -1e30};
  for (const auto& vs : verts)
    for (const auto& v : vs) {
      cyl.radius = std::max(cyl.radius, static_cast<double>(std::hypot(v.x(), v.y())));
      cyl.z_lo = std::min(cyl.z_lo, static_cast<double>(v.z()));
      cyl.z_hi = std::max(cyl.z_hi, static_cast<double>(v.z()));
    }
  cyl.radius = cyl.radius * 1.02 + 0.01;
  cyl.z_lo -= 0.01;
  cyl.z_hi += 0.01;
  capture::Capture cap;
  cap.root = out;
  cap.cameras = default_cameras(cyl, o.width, o.height);
  cap.frames = turntable_frames(N, o.step_deg);
  const int C = static_cast<int>(cap.cameras.size());

  // Ground truth: rest mesh, posed meshes, joint angles, true cameras.
  ctx.report(0.03, "synth", "ground truth");
  const auto t_gt = Clock::now();
  const fs::path gt = out / "ground_truth";
  fs::create_directories(gt);
  geometry::Mesh rest = model.rest;
  geometry::write_ply(gt / "rest.ply", rest);
  tt::parallel_for(0, static_cast<size_t>(N), [&](size_t t) {
    geometry::Mesh m;
    m.vertices = verts[t];
    m.triangles = model.rest.triangles;
    m.colors = model.rest.colors;
    geometry::write_ply(gt / frame_file("mesh_", static_cast<int>(t), ".ply"), m);
  });
  {
    nlohmann::json frames = nlohmann::json::array();
    for (int t = 0; t < N; ++t) frames.push_back({{"index", t}, {"pose", body::pose_to_json(model.skeleton, poses[t])}});
    write_json_atomic(gt / "joint_angles.json",
                      {{"format", "turntable-synth-poses"},
                       {"version", 1},
                       {"subject", subj.name},
                       {"motion", motion_name(o.motion)},
                       {"seed", o.seed},
                       {"units", "degrees, metres"},
                       {"skeleton", body::skeleton_to_json(model.skeleton)},
                       {"base_pose", body::pose_to_json(model.skeleton, subj.base_pose)},
                       {"frames", frames}});
    write_json_atomic(gt / "cameras.json", {{"cameras", cameras_json(cap)}});
  }

  r.ground_truth_s = since(t_gt);
  // Rendering: colour images (shaded, multisampled, blue backdrop) and masks (no antialiasing).
  ctx.report(0.08, "synth", "rendering");
  const bool noisy = o.noise == NoiseKind::kRealistic;
  {
    auto gl = render::create_headless_context();
    std::unique_ptr<render::Framebuffer> fb_colour;
    try {
      fb_colour = std::make_unique<render::Framebuffer>(o.width, o.height, std::max(0, o.colour_samples));
    } catch (const std::runtime_error&) {
      fb_colour = std::make_unique<render::Framebuffer>(o.width, o.height, 0);  // no multisampling here
    }
    render::Framebuffer fb_mask(o.width, o.height, 0);
    render::CameraRenderer renderer;
    geometry::Mesh gpu_src = model.rest;
    render::GpuMesh gpu(gpu_src);
    std::unique_ptr<render::Texture> texture;
    const bool textured = !subj.texture.empty() && model.rest.uvs.size() == model.rest.vertices.size();
    if (textured) texture = std::make_unique<render::Texture>(subj.texture);
    const render::ShadeMode shade = textured ? render::ShadeMode::kShadedTexture : render::ShadeMode::kShadedColor;
    const float bg[3] = {kBackdropRgb[0] / 255.f, kBackdropRgb[1] / 255.f, kBackdropRgb[2] / 255.f};

    std::vector<cv::Mat> colour(static_cast<size_t>(C)), mask(static_cast<size_t>(C));
    for (int t = 0; t < N; ++t) {
      ctx.check_stop();
      const auto t_render = Clock::now();
      geometry::Mesh posed;
      posed.vertices = std::move(verts[static_cast<size_t>(t)]);
      posed.triangles = model.rest.triangles;
      const std::vector<geometry::Vec3f> normals = geometry::vertex_normals(posed);
      gpu.update_positions(posed.vertices, &normals);
      for (int c = 0; c < C; ++c) {
        const Eigen::Matrix4d cam_from_table = cap.camera_from_table(c, t);
        fb_colour->clear(bg[0], bg[1], bg[2], 1.f);
        renderer.draw(gpu, cap.cameras[c], cam_from_table, shade, texture.get());
        colour[static_cast<size_t>(c)] = fb_colour->read_bgr();
        fb_mask.clear();
        renderer.draw(gpu, cap.cameras[c], cam_from_table, render::ShadeMode::kSilhouette);
        mask[static_cast<size_t>(c)] = fb_mask.read_mask();
      }
      r.render_s += since(t_render);
      const auto t_write = Clock::now();
      // Noise and PNG encoding in parallel (per-image seeds: independent of thread order).
      tt::parallel_for(0, static_cast<size_t>(2 * C), [&](size_t k) {
        const int c = static_cast<int>(k / 2);
        if (k % 2 == 0) {
          cv::Mat& img = colour[static_cast<size_t>(c)];
          if (noisy) add_colour_noise(img, Rng::stream(o.seed, 1, static_cast<std::uint64_t>(c), t).next());
          capture::write_image(cap, c, t, img);
        } else {
          cv::Mat& m = mask[static_cast<size_t>(c)];
          if (noisy) m = noisy_mask(m, Rng::stream(o.seed, 2, static_cast<std::uint64_t>(c), t).next());
          capture::write_mask(cap, c, t, m);
        }
      });
      r.write_s += since(t_write);
      ctx.report(0.08 + 0.9 * (t + 1) / N, "synth", "frame " + std::to_string(t + 1) + "/" + std::to_string(N));
    }
  }

  // Clean plates of the empty turntable (the backdrop), for segmentation.
  for (int c = 0; c < C; ++c) {
    cv::Mat plate(o.height, o.width, CV_8UC3, cv::Scalar(kBackdropRgb[2], kBackdropRgb[1], kBackdropRgb[0]));
    if (noisy) add_colour_noise(plate, Rng::stream(o.seed, 3, static_cast<std::uint64_t>(c)).next());
    std::vector<uchar> png;
    cv::imencode(".png", plate, png);
    write_file_atomic(cap.background_path(c), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }

  // capture.json last: with noise, the calibration the "rig" reports is slightly wrong.
  capture::Capture manifest = cap;
  if (noisy)
    for (int c = 0; c < C; ++c)
      manifest.cameras[c] = perturb_camera(cap.cameras[c], Rng::stream(o.seed, 4, static_cast<std::uint64_t>(c)).next());
  manifest.extra = nlohmann::json::object();
  manifest.extra["generator"] = {{"program", kProgram},
                                 {"subject", subj.name},
                                 {"motion", motion_name(o.motion)},
                                 {"seed", o.seed},
                                 {"noise", noise_name(o.noise)},
                                 {"step_deg", o.step_deg},
                                 {"backdrop_rgb", {kBackdropRgb[0], kBackdropRgb[1], kBackdropRgb[2]}}};
  if (noisy) manifest.extra["generator"]["calibration_noise"] = {{"principal_point_px", 0.5}, {"rotation_deg", 0.2}};
  capture::write_capture_json(manifest);
  fs::remove(out / kMarker);

  r.folder = out;
  r.subject = subj.name;
  r.motion = motion_name(o.motion);
  r.noise = noise_name(o.noise);
  r.frames = N;
  r.cameras = C;
  r.vertices = static_cast<int>(model.rest.vertices.size());
  r.triangles = static_cast<int>(model.rest.triangles.size());
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  ctx.report(1.0, "synth", "done");
  return r;
}

}  // namespace tt::synth
