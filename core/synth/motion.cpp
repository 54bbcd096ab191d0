#include "core/synth/motion.hpp"

#include <algorithm>
#include <cmath>

#include "core/synth/random.hpp"
#include "core/util/error.hpp"

namespace tt::synth {

// Implemented in motion_amc.cpp (needs the body room's ASF/AMC reader).
std::vector<Eigen::VectorXd> amc_motion(const Subject& subject, const fs::path& amc, int frames,
                                        const MotionAmplitude& amplitude);

MotionSpec parse_motion(const std::string& s) {
  MotionSpec m;
  if (s == "still") m.kind = MotionKind::kStill;
  else if (s == "wobble") m.kind = MotionKind::kWobble;
  else if (s == "plaid") m.kind = MotionKind::kPlaid;
  else if (s.rfind("amc:", 0) == 0 && s.size() > 4) {
    m.kind = MotionKind::kAmc;
    m.amc_file = s.substr(4);
  } else {
    input_error("--motion: unknown motion '" + s + "' (expected still, wobble, plaid or amc:FILE)");
  }
  return m;
}

std::string motion_name(const MotionSpec& m) {
  switch (m.kind) {
    case MotionKind::kStill: return "still";
    case MotionKind::kWobble: return "wobble";
    case MotionKind::kPlaid: return "plaid";
    case MotionKind::kAmc: return "amc:" + m.amc_file.string();
  }
  return "?";
}

bool MotionAmplitude::operator==(const MotionAmplitude& o) const {
  return back == o.back && neck == o.neck && clavicle == o.clavicle && shoulder == o.shoulder && elbow == o.elbow;
}

MotionAmplitude default_amplitude(MotionKind kind) {
  const MotionAmplitude w;
  switch (kind) {
    case MotionKind::kStill: return {0, 0, 0, 0, 0};
    case MotionKind::kPlaid: return {2 * w.back, 2 * w.neck, 2 * w.clavicle, 2 * w.shoulder, 2 * w.elbow};
    default: return w;
  }
}

MotionAmplitude amplitude_of(const MotionSpec& spec) {
  return spec.amplitude ? *spec.amplitude : default_amplitude(spec.kind);
}

MotionAmplitude parse_amplitude(const std::string& s, const MotionAmplitude& base) {
  const std::string expected = " (expected GROUP=DEG[,GROUP=DEG...] with GROUP back, neck, clavicle, shoulder or elbow)";
  MotionAmplitude a = base;
  if (s.empty()) input_error("--amplitude: empty" + expected);
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = std::min(s.find(',', start), s.size());
    const std::string part = s.substr(start, comma - start);
    const size_t eq = part.find('=');
    if (eq == std::string::npos) input_error("--amplitude: '" + part + "' has no '='" + expected);
    const std::string key = part.substr(0, eq), value = part.substr(eq + 1);
    double* slot = key == "back" ? &a.back : key == "neck" ? &a.neck : key == "clavicle" ? &a.clavicle
                 : key == "shoulder" ? &a.shoulder : key == "elbow" ? &a.elbow : nullptr;
    if (!slot) input_error("--amplitude: unknown joint group '" + key + "'" + expected);
    size_t used = 0;
    double deg = 0;
    try {
      deg = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size() || !std::isfinite(deg))
      input_error("--amplitude: " + key + "='" + value + "' is not a number of degrees");
    if (deg < 0 || deg > 90) input_error("--amplitude: " + key + "=" + value + " is outside 0 to 90 degrees");
    *slot = deg;
    start = comma + 1;
  }
  return a;
}

nlohmann::json amplitude_to_json(const MotionAmplitude& a) {
  return {{"back", a.back}, {"neck", a.neck}, {"clavicle", a.clavicle}, {"shoulder", a.shoulder}, {"elbow", a.elbow}};
}

double amplitude_deg(const MotionAmplitude& a, BoneRole role) {
  switch (role) {
    case BoneRole::kBack:
    case BoneRole::kThorax: return a.back;
    case BoneRole::kNeck:
    case BoneRole::kHead: return a.neck;
    case BoneRole::kClavicle: return a.clavicle;
    case BoneRole::kHumerus: return a.shoulder;
    case BoneRole::kRadius: return a.elbow;
    default: return 0.0;
  }
}

double wobble_amplitude_deg(BoneRole role) { return amplitude_deg(MotionAmplitude{}, role); }

fs::path asf_for_amc(const fs::path& amc) {
  const fs::path dir = amc.parent_path();
  const std::string stem = amc.stem().string();
  std::vector<fs::path> tried = {dir / (stem + ".asf")};
  if (const auto u = stem.find('_'); u != std::string::npos && u > 0) tried.push_back(dir / (stem.substr(0, u) + ".asf"));
  for (const auto& p : tried)
    if (fs::exists(p)) return p;
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "" : " or ") + p.string();
  input_error(amc.string() + ": no skeleton for this clip (looked for " + list + ")");
}

namespace {

/// A smooth random signal over `frames` samples with max |s| = 1: a sum of three sinusoids of
/// 0.4 to 1.6 cycles per sequence with random phases and weights.
std::vector<double> smooth_signal(Rng& rng, int frames) {
  const int n = std::max(frames, 1);
  struct Wave {
    double freq, phase, amp;
  };
  Wave w[3];
  for (auto& x : w) {
    x.freq = rng.uniform(0.4, 1.6);
    x.phase = rng.uniform(0.0, 2.0 * M_PI);
    x.amp = rng.uniform(0.3, 1.0);
  }
  std::vector<double> s(static_cast<size_t>(n));
  double peak = 0;
  // Motion over a 30-frame-like time base so that short test sequences move as smoothly.
  const double span = std::max(n, 30);
  for (int t = 0; t < n; ++t) {
    double v = 0;
    for (const auto& x : w) v += x.amp * std::sin(2.0 * M_PI * x.freq * t / span + x.phase);
    s[static_cast<size_t>(t)] = v;
    peak = std::max(peak, std::abs(v));
  }
  if (peak > 1e-9)
    for (double& v : s) v /= peak;
  return s;
}

}  // namespace

std::vector<Eigen::VectorXd> make_motion(const Subject& subject, const MotionSpec& spec, int frames,
                                         std::uint64_t seed) {
  const body::Skeleton& sk = subject.model.skeleton;
  if (frames < 1) input_error("--frames: must be at least 1");
  if (subject.base_pose.size() != sk.dof_count()) input_error(subject.name + ": base pose size differs from the skeleton's");
  if (spec.kind == MotionKind::kAmc) return amc_motion(subject, spec.amc_file, frames, amplitude_of(spec));

  std::vector<Eigen::VectorXd> out(static_cast<size_t>(frames), subject.base_pose);
  if (spec.kind == MotionKind::kStill) return out;
  const MotionAmplitude amplitude = amplitude_of(spec);
  const std::vector<RoleOf> roles = bone_roles(sk);
  for (int b = 0; b < sk.bone_count(); ++b) {
    const double amp = amplitude_deg(amplitude, roles[b].role);
    if (amp <= 0) continue;
    const int off = sk.dof_offset(b);
    for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
      if (sk.bones[b].dofs[k].type != body::DofType::kRotation) continue;
      Rng rng = Rng::stream(seed, 0x6d6f74696f6eULL, static_cast<std::uint64_t>(b), k);  // "motion"
      const double a = amp * rng.uniform(0.7, 1.0);
      const std::vector<double> s = smooth_signal(rng, frames);
      for (int t = 0; t < frames; ++t) out[static_cast<size_t>(t)][off + static_cast<int>(k)] += a * s[static_cast<size_t>(t)];
    }
  }
  for (auto& th : out) th = sk.clamp(th);
  return out;
}

}  // namespace tt::synth
