#pragma once
// Synthetic turntable captures with ground truth (the paper's Sec. 4 experiment as a generator):
// a skinned subject (arms down, in an A-pose or out) on a turntable, small motions, three
// calibrated cameras (one of the named layouts), colour images and masks rendered through the
// GL renderer (headless EGL), written as a capture folder (CAPTURE_FORMAT.md) with
//   ground_truth/mesh_%04d.ply   the posed mesh per frame, table frame
//   ground_truth/rest.ply        the rest mesh (θ = 0)
//   ground_truth/joint_angles.json  {skeleton, base_pose, frames: [{index, pose}], ...}
//   ground_truth/cameras.json    the true cameras (differ from capture.json with noise) and,
//                                with table noise, the true table angles
// The folder is written in place and capture.json comes last, so a half-written capture is
// never mistaken for a complete one.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/synth/motion.hpp"
#include "core/synth/rig.hpp"
#include "core/synth/subject.hpp"
#include "core/util/job.hpp"

namespace tt::synth {

namespace fs = std::filesystem;

enum class NoiseKind { kNone, kRealistic };
NoiseKind parse_noise(const std::string& s);  // "none" | "realistic"
std::string noise_name(NoiseKind n);

/// The subject's upper arms: down (~75° below horizontal, close to the body), a (the A-pose,
/// 45°) or out (10° below horizontal, ~80° from the trunk).
enum class ArmPose { kDown, kA, kOut };
ArmPose parse_arms(const std::string& s);  // "down" | "a" | "out"
std::string arms_name(ArmPose a);
double arm_down_deg(ArmPose a);  // the upper arms' angle below horizontal

/// ideal: shaded colour images multisampled `colour_samples` times and masks by the pixel-centre
/// rule (what the tracker's own rendering does). realistic: every pass supersampled (up to 4x4
/// samples a pixel, box-filtered), colour lit by a fixed key and fill light in the world (so the
/// shading changes as the table turns) on the subject's texture or procedural outfit, and masks
/// taken from the same rendering: a pixel is in when more than half its samples see the subject
/// (exactly half: on alternate pixels, so the area has no bias).
enum class RenderKind { kIdeal, kRealistic };
RenderKind parse_render(const std::string& s);  // "ideal" | "realistic"
std::string render_name(RenderKind r);

/// The blue backdrop behind the subject (RGB), a colour key for segmentation.
constexpr unsigned char kBackdropRgb[3] = {38, 64, 196};

struct SynthOptions {
  SubjectKind subject = SubjectKind::kMannequin;
  MotionSpec motion;          // default: wobble, wobble's amplitudes
  ArmPose arms = ArmPose::kA;
  CameraLayout layout = CameraLayout::kStandard;  // rig.hpp; frames, step and size: see use_layout
  int frames = 30;
  double step_deg = 12.0;     // turntable step per frame
  int width = 800, height = 600;
  std::uint64_t seed = 1;
  NoiseKind noise = NoiseKind::kNone;  // realistic: mask and colour noise, and the two below
  /// Calibration error scale (1: principal point 0.5 px, rotation 0.2°); unset: 1 with
  /// realistic noise, else 0.
  std::optional<double> calib_noise;
  /// Sigma (degrees) of each frame's true table angle around the nominal one capture.json
  /// reports; unset: 0.15 with realistic noise, else 0.
  std::optional<double> table_noise_deg;
  RenderKind render = RenderKind::kIdeal;
  fs::path shared_data;       // for makehuman / cesiumman (see shared_data_dir)
  fs::path subject_file;      // for SubjectKind::kGltf: a skinned glTF body
  int colour_samples = 4;     // multisampling of the ideal colour images (ideal masks are never antialiased)
};

/// Selects a camera layout with its frames, step and image size (set them afterwards to override).
void use_layout(SynthOptions& o, CameraLayout layout);

/// The effective calibration noise scale and table-angle sigma of the options.
double calib_noise_of(const SynthOptions& o);
double table_noise_deg_of(const SynthOptions& o);

/// "800x600" -> width, height; InputError otherwise.
void parse_size(const std::string& s, int& width, int& height);

struct SynthResult {
  fs::path folder;
  std::string subject, motion, noise, arms, layout, render;
  int frames = 0, cameras = 0, vertices = 0, triangles = 0;
  double seconds = 0;                 // wall time of generate()
  double pose_s = 0, ground_truth_s = 0, render_s = 0, write_s = 0;  // phases (write: noise + PNG)
  nlohmann::json to_json() const;
};

/// Generates a capture into `out` (created; an existing folder must be empty or a previous
/// synthetic capture). Reports progress under phase "synth" and honours ctx's stop token
/// (tt::Cancelled; the folder is then left without capture.json). Needs a headless GL context
/// (made on the calling thread).
SynthResult generate(const SynthOptions& o, const fs::path& out, const JobContext& ctx);

/// The same with a caller's subject (options.subject is then ignored).
SynthResult generate(const SynthOptions& o, const Subject& subject, const fs::path& out, const JobContext& ctx);

}  // namespace tt::synth
