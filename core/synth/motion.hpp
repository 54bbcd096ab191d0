#pragma once
// Motions of the synthetic subject (paper Sec. 4: "small motions in the back, neck, and arms"):
// still (the rigid control), wobble (smooth random motion: back/thorax about ±4°, neck/head ±8°,
// clavicles, upper arms and forearms ±10°, legs and root still so the feet stay planted), plaid
// (about twice wobble, the paper's hardest set) and amc (a real CMU clip, retargeted by bone
// role and freedom name, centred on its mean and scaled down to wobble-sized motion). Every
// pose is the subject's base pose plus the motion, clamped to the joint limits.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"

namespace tt::synth {

enum class MotionKind { kStill, kWobble, kPlaid, kAmc };

struct MotionSpec {
  MotionKind kind = MotionKind::kWobble;
  fs::path amc_file;  // kAmc: the clip; its skeleton is <stem>.asf or <subject>.asf beside it
};

/// "still" | "wobble" | "plaid" | "amc:FILE"; InputError naming the accepted forms.
MotionSpec parse_motion(const std::string& s);
std::string motion_name(const MotionSpec& m);

/// Wobble amplitude (degrees) of a bone role; 0 for bones that stay still.
double wobble_amplitude_deg(BoneRole role);

/// The ASF skeleton file of an AMC clip: <stem>.asf, else <part before '_'>.asf, in its folder.
/// InputError naming the paths tried.
fs::path asf_for_amc(const fs::path& amc);

/// θ_t for t = 0..frames-1 (deterministic in seed).
std::vector<Eigen::VectorXd> make_motion(const Subject& subject, const MotionSpec& spec, int frames,
                                         std::uint64_t seed);

}  // namespace tt::synth
