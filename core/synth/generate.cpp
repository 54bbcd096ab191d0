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
#include "core/synth/frame_render.hpp"
#include "core/synth/noise.hpp"
#include "core/synth/pose_tools.hpp"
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
  const double calib = calib_noise_of(o), table = table_noise_deg_of(o);
  if (!std::isfinite(calib) || calib < 0 || calib > 20) input_error("--calib-noise: must be between 0 and 20");
  if (!std::isfinite(table) || table < 0 || table > 10) input_error("--table-noise: must be between 0 and 10 degrees");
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
          {"noise", noise},            {"arms", arms},           {"layout", layout},
          {"render", render},          {"frames", frames},       {"cameras", cameras},
          {"vertices", vertices},      {"triangles", triangles}, {"seconds", seconds},
          {"phases_s", {{"pose", pose_s}, {"ground_truth", ground_truth_s}, {"render", render_s}, {"write", write_s}}}};
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The space the subject sweeps on the turntable, with a small margin.
AxisCylinder swept_space(const std::vector<std::vector<geometry::Vec3f>>& verts) {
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
  return cyl;
}

/// The true table angle errors of each frame (degrees; all 0 without table noise).
std::vector<double> table_errors_deg(const SynthOptions& o) {
  std::vector<double> e(static_cast<size_t>(o.frames), 0.0);
  const double sigma = table_noise_deg_of(o);
  if (sigma > 0)
    for (int t = 0; t < o.frames; ++t)
      e[static_cast<size_t>(t)] = sigma * Rng::stream(o.seed, 5, static_cast<std::uint64_t>(t)).normal();
  return e;
}

/// The subject in the options' arm pose: itself for the A-pose, else a copy whose base pose has
/// the arms aimed exactly from θ = 0 (pose_tools.hpp's base_pose).
const Subject& with_arms(const SynthOptions& o, const Subject& subj, Subject& storage) {
  if (o.arms == ArmPose::kA) return subj;
  storage = subj;
  BasePoseOptions bp;
  bp.arm_down_deg = arm_down_deg(o.arms);
  bp.exact_arms = true;
  storage.base_pose = base_pose(subj.model.skeleton, bp);
  return storage;
}

/// Rest mesh, posed meshes, joint angles and the true cameras (and table angles).
void write_ground_truth(const SynthOptions& o, const Subject& subj, const std::vector<Eigen::VectorXd>& poses,
                        const std::vector<std::vector<geometry::Vec3f>>& verts, const capture::Capture& cap,
                        const std::vector<double>& table_errors) {
  const body::SkinnedModel& model = subj.model;
  const int N = o.frames;
  const fs::path gt = cap.root / "ground_truth";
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
  nlohmann::json cams = {{"cameras", cameras_json(cap)}};
  if (table_noise_deg_of(o) > 0) {
    nlohmann::json angles = nlohmann::json::array();
    for (int t = 0; t < N; ++t) angles.push_back(o.step_deg * t + table_errors[static_cast<size_t>(t)]);
    cams["table_angles_deg"] = angles;
  }
  write_json_atomic(gt / "cameras.json", cams);
}

/// Renders every frame through every camera, adds the image noise and writes the PNGs.
void render_frames(const SynthOptions& o, const Subject& subj, const capture::Capture& cap,
                   std::vector<std::vector<geometry::Vec3f>>& verts, const JobContext& ctx, SynthResult& r) {
  const int N = o.frames, C = static_cast<int>(cap.cameras.size());
  const bool noisy = o.noise == NoiseKind::kRealistic;
  FrameRenderer renderer(o, subj);
  std::vector<cv::Mat> colour(static_cast<size_t>(C)), mask(static_cast<size_t>(C));
  for (int t = 0; t < N; ++t) {
    ctx.check_stop();
    const auto t_render = Clock::now();
    renderer.set_pose(verts[static_cast<size_t>(t)], cap.frames[static_cast<size_t>(t)].table_to_world.topLeftCorner<3, 3>());
    std::vector<geometry::Vec3f>().swap(verts[static_cast<size_t>(t)]);  // no longer needed
    for (int c = 0; c < C; ++c)
      renderer.render(cap.cameras[c], cap.camera_from_table(c, t), colour[static_cast<size_t>(c)],
                      mask[static_cast<size_t>(c)]);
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

/// Clean plates of the empty turntable (the backdrop), for segmentation.
void write_backdrops(const SynthOptions& o, const capture::Capture& cap) {
  for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c) {
    cv::Mat plate(o.height, o.width, CV_8UC3, cv::Scalar(kBackdropRgb[2], kBackdropRgb[1], kBackdropRgb[0]));
    if (o.noise == NoiseKind::kRealistic)
      add_colour_noise(plate, Rng::stream(o.seed, 3, static_cast<std::uint64_t>(c)).next());
    std::vector<uchar> png;
    cv::imencode(".png", plate, png);
    write_file_atomic(cap.background_path(c), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }
}

/// capture.json's "generator" block: every option that shaped the capture.
nlohmann::json generator_json(const SynthOptions& o, const Subject& subj, const std::vector<double>& table_errors) {
  nlohmann::json g = {{"program", kProgram},
                      {"subject", subj.name},
                      {"motion", motion_name(o.motion)},
                      {"amplitude_deg", amplitude_to_json(amplitude_of(o.motion))},
                      {"arms", arms_name(o.arms)},
                      {"arm_down_deg", arm_down_deg(o.arms)},
                      {"layout", layout_name(o.layout)},
                      {"render", render_name(o.render)},
                      {"seed", o.seed},
                      {"noise", noise_name(o.noise)},
                      {"step_deg", o.step_deg},
                      {"backdrop_rgb", {kBackdropRgb[0], kBackdropRgb[1], kBackdropRgb[2]}}};
  if (o.render == RenderKind::kRealistic) {
    const int f = realistic_supersampling(o.width, o.height);
    g["mask_rule"] = "coverage > 1/2 of " + std::to_string(f * f) + " samples a pixel (= 1/2: on alternate pixels)";
  } else {
    g["mask_rule"] = "pixel centre";
  }
  if (const double s = calib_noise_of(o); s > 0)
    g["calibration_noise"] = {{"principal_point_px", 0.5 * s}, {"rotation_deg", 0.2 * s}};
  if (const double sigma = table_noise_deg_of(o); sigma > 0)
    g["table_noise"] = {{"sigma_deg", sigma}, {"angle_error_deg", table_errors}};
  return g;
}

/// capture.json last: with noise, the calibration and table angles the "rig" reports are
/// slightly wrong (the images keep the true ones).
void write_manifest(const SynthOptions& o, const Subject& subj, const capture::Capture& cap,
                    const std::vector<double>& table_errors) {
  capture::Capture manifest = cap;
  manifest.frames = turntable_frames(o.frames, o.step_deg);
  if (const double s = calib_noise_of(o); s > 0)
    for (size_t c = 0; c < cap.cameras.size(); ++c)
      manifest.cameras[c] =
          perturb_camera(cap.cameras[c], Rng::stream(o.seed, 4, static_cast<std::uint64_t>(c)).next(), 0.5 * s, 0.2 * s);
  manifest.extra = nlohmann::json::object();
  manifest.extra["generator"] = generator_json(o, subj, table_errors);
  capture::write_capture_json(manifest);
}

}  // namespace

SynthResult generate(const SynthOptions& o, const Subject& given, const fs::path& out, const JobContext& ctx) {
  const auto t_start = Clock::now();
  SynthResult r;
  check_options(o);
  Subject rebased;
  const Subject& subj = with_arms(o, given, rebased);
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

  // The cameras that see all of the swept space, and the frames as the table really turned.
  capture::Capture cap;
  cap.root = out;
  cap.cameras = layout_cameras(o.layout, swept_space(verts), o.width, o.height);
  const std::vector<double> table_errors = table_errors_deg(o);
  cap.frames = turntable_frames(o.frames, o.step_deg, table_errors);  // as the table really turned

  ctx.report(0.03, "synth", "ground truth");
  const auto t_gt = Clock::now();
  write_ground_truth(o, subj, poses, verts, cap, table_errors);
  r.ground_truth_s = since(t_gt);

  ctx.report(0.08, "synth", "rendering");
  render_frames(o, subj, cap, verts, ctx, r);
  write_backdrops(o, cap);
  write_manifest(o, subj, cap, table_errors);
  fs::remove(out / kMarker);

  r.folder = out;
  r.subject = subj.name;
  r.motion = motion_name(o.motion);
  r.noise = noise_name(o.noise);
  r.arms = arms_name(o.arms);
  r.layout = layout_name(o.layout);
  r.render = render_name(o.render);
  r.frames = N;
  r.cameras = static_cast<int>(cap.cameras.size());
  r.vertices = static_cast<int>(model.rest.vertices.size());
  r.triangles = static_cast<int>(model.rest.triangles.size());
  r.seconds = since(t_start);
  ctx.report(1.0, "synth", "done");
  return r;
}

}  // namespace tt::synth
