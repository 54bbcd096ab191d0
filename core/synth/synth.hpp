#pragma once
// Synthetic turntable captures with ground truth (the paper's Sec. 4 experiment as a generator):
// a skinned subject in an A-pose on a turntable, small motions, three calibrated cameras,
// colour images and masks rendered through the GL renderer (headless EGL), written as a capture
// folder (CAPTURE_FORMAT.md) with
//   ground_truth/mesh_%04d.ply   the posed mesh per frame, table frame
//   ground_truth/rest.ply        the rest mesh (θ = 0)
//   ground_truth/joint_angles.json  {skeleton, base_pose, frames: [{index, pose}], ...}
//   ground_truth/cameras.json    the true cameras (differ from capture.json with noise)
// The folder is written in place and capture.json comes last, so a half-written capture is
// never mistaken for a complete one.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/synth/motion.hpp"
#include "core/synth/subject.hpp"
#include "core/util/job.hpp"

namespace tt::synth {

namespace fs = std::filesystem;

enum class NoiseKind { kNone, kRealistic };
NoiseKind parse_noise(const std::string& s);  // "none" | "realistic"
std::string noise_name(NoiseKind n);

/// The blue backdrop behind the subject (RGB), a colour key for segmentation.
constexpr unsigned char kBackdropRgb[3] = {38, 64, 196};

struct SynthOptions {
  SubjectKind subject = SubjectKind::kMannequin;
  MotionSpec motion;          // default: wobble
  int frames = 30;
  double step_deg = 12.0;     // turntable step per frame
  int width = 800, height = 600;
  std::uint64_t seed = 1;
  NoiseKind noise = NoiseKind::kNone;
  fs::path shared_data;       // for makehuman / cesiumman (see shared_data_dir)
  int colour_samples = 4;     // multisampling of the colour images (masks are never antialiased)
};

/// "800x600" -> width, height; InputError otherwise.
void parse_size(const std::string& s, int& width, int& height);

struct SynthResult {
  fs::path folder;
  std::string subject, motion, noise;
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
