#pragma once
// Motions of the synthetic subject (paper Sec. 4: "small motions in the back, neck, and arms"):
// still (the rigid control), wobble (smooth random motion: back/thorax about ±4°, neck/head ±8°,
// clavicles, upper arms and forearms ±10°, legs and root still so the feet stay planted), plaid
// (about twice wobble, the paper's hardest set) and amc (a real CMU clip, retargeted by bone
// role and freedom name, centred on its mean and scaled down to wobble-sized motion). The
// amplitudes per joint group can be set (MotionAmplitude). Every pose is the subject's base
// pose plus the motion, clamped to the joint limits.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"

namespace tt::synth {

enum class MotionKind { kStill, kWobble, kPlaid, kAmc };

/// Peak motion (degrees) per joint group: back (back, thorax), neck (neck, head), clavicle,
/// shoulder (humerus) and elbow (radius). Each rotational freedom of a group draws 70-100% of it.
struct MotionAmplitude {
  double back = 4.0, neck = 8.0, clavicle = 10.0, shoulder = 10.0, elbow = 10.0;
  bool operator==(const MotionAmplitude& o) const;
};

struct MotionSpec {
  MotionKind kind = MotionKind::kWobble;
  fs::path amc_file;  // kAmc: the clip; its skeleton is <stem>.asf or <subject>.asf beside it
  std::optional<MotionAmplitude> amplitude;  // unset: default_amplitude(kind)
};

/// "still" | "wobble" | "plaid" | "amc:FILE"; InputError naming the accepted forms.
MotionSpec parse_motion(const std::string& s);
std::string motion_name(const MotionSpec& m);

/// The amplitudes of a motion kind: wobble's (and amc's) defaults, plaid twice those, still 0.
MotionAmplitude default_amplitude(MotionKind kind);
/// The spec's amplitudes: its own when set, else its kind's defaults.
MotionAmplitude amplitude_of(const MotionSpec& spec);

/// "back=6,neck=12,elbow=15": the named groups set (degrees, 0 to 90), the others kept from
/// `base`; InputError naming the bad part.
MotionAmplitude parse_amplitude(const std::string& s, const MotionAmplitude& base);
nlohmann::json amplitude_to_json(const MotionAmplitude& a);

/// The amplitude (degrees) of a bone role under `a`; 0 for bones that stay still.
double amplitude_deg(const MotionAmplitude& a, BoneRole role);
/// Wobble amplitude (degrees) of a bone role; 0 for bones that stay still.
double wobble_amplitude_deg(BoneRole role);

/// The ASF skeleton file of an AMC clip: <stem>.asf, else <part before '_'>.asf, in its folder.
/// InputError naming the paths tried.
fs::path asf_for_amc(const fs::path& amc);

/// θ_t for t = 0..frames-1 (deterministic in seed).
std::vector<Eigen::VectorXd> make_motion(const Subject& subject, const MotionSpec& spec, int frames,
                                         std::uint64_t seed);

}  // namespace tt::synth
