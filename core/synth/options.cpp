// The generator's named options: arm poses, render kinds, layouts' defaults and noise knobs.
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"

namespace tt::synth {

ArmPose parse_arms(const std::string& s) {
  if (s == "down") return ArmPose::kDown;
  if (s == "a") return ArmPose::kA;
  if (s == "out") return ArmPose::kOut;
  input_error("--arms: unknown arm pose '" + s + "' (expected down, a or out)");
}

std::string arms_name(ArmPose a) {
  switch (a) {
    case ArmPose::kDown: return "down";
    case ArmPose::kA: return "a";
    case ArmPose::kOut: return "out";
  }
  return "?";
}

double arm_down_deg(ArmPose a) {
  switch (a) {
    case ArmPose::kDown: return 75.0;
    case ArmPose::kOut: return 10.0;
    default: return BasePoseOptions{}.arm_down_deg;
  }
}

RenderKind parse_render(const std::string& s) {
  if (s == "ideal") return RenderKind::kIdeal;
  if (s == "realistic") return RenderKind::kRealistic;
  input_error("--render: unknown value '" + s + "' (expected ideal or realistic)");
}

std::string render_name(RenderKind r) { return r == RenderKind::kRealistic ? "realistic" : "ideal"; }

void use_layout(SynthOptions& o, CameraLayout layout) {
  const LayoutDefaults d = layout_defaults(layout);
  o.layout = layout;
  o.frames = d.frames;
  o.step_deg = d.step_deg;
  o.width = d.width;
  o.height = d.height;
}

double calib_noise_of(const SynthOptions& o) {
  if (o.calib_noise) return *o.calib_noise;
  return o.noise == NoiseKind::kRealistic ? 1.0 : 0.0;
}

double table_noise_deg_of(const SynthOptions& o) {
  if (o.table_noise_deg) return *o.table_noise_deg;
  return o.noise == NoiseKind::kRealistic ? 0.15 : 0.0;
}

}  // namespace tt::synth
