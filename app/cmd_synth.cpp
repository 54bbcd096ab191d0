// turntable synth --out DIR [...]: write a synthetic turntable capture with ground truth.
#include <iostream>

#include "app/command.hpp"
#include "core/synth/synth.hpp"

namespace {

/// The shared data folder of this build: $TT_SHARED_DATA, else the compiled default.
std::filesystem::path app_shared_data() { return tt::synth::shared_data_dir(TT_SHARED_DATA_DEFAULT); }

struct SynthArgs {
  std::string out, subject = "mannequin", motion = "wobble", size = "800x600", noise = "none";
  std::string arms = "a", amplitude, layout = "standard", render = "ideal";
  int frames = 30;
  double step_deg = 12.0, calib_noise = 0, table_noise_deg = 0;
  std::uint64_t seed = 1;
  bool json = false, quiet = false;
  // Options given on the command line (the others take the layout's or the noise's defaults).
  CLI::Option *frames_opt = nullptr, *step_opt = nullptr, *size_opt = nullptr, *calib_opt = nullptr,
              *table_opt = nullptr;
};

/// The generator's options from the arguments: the layout's defaults, then what was given.
tt::synth::SynthOptions synth_options(const SynthArgs& a) {
  tt::synth::SynthOptions o;
  tt::synth::use_layout(o, tt::synth::parse_layout(a.layout));
  o.subject = tt::synth::parse_subject(a.subject, &o.subject_file);
  o.motion = tt::synth::parse_motion(a.motion);
  if (!a.amplitude.empty())
    o.motion.amplitude = tt::synth::parse_amplitude(a.amplitude, tt::synth::default_amplitude(o.motion.kind));
  o.arms = tt::synth::parse_arms(a.arms);
  o.render = tt::synth::parse_render(a.render);
  if (a.frames_opt->count()) o.frames = a.frames;
  if (a.step_opt->count()) o.step_deg = a.step_deg;
  if (a.size_opt->count()) tt::synth::parse_size(a.size, o.width, o.height);
  o.seed = a.seed;
  o.noise = tt::synth::parse_noise(a.noise);
  if (a.calib_opt->count()) o.calib_noise = a.calib_noise;
  if (a.table_opt->count()) o.table_noise_deg = a.table_noise_deg;
  o.shared_data = app_shared_data();
  return o;
}

tt::app::Registrar reg(
    "synth",
    "Write a synthetic turntable capture (mannequin or a real body, small motions, 3 cameras) with ground truth",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<SynthArgs>();
      sub.add_option("--out", a->out, "Output capture folder (new, empty, or a previous synthetic capture)")->required();
      sub.add_option("--subject", a->subject, "mannequin | makehuman | cesiumman | gltf:FILE (any skinned glTF body)")->capture_default_str();
      sub.add_option("--motion", a->motion, "still | wobble | plaid | amc:FILE")->capture_default_str();
      sub.add_option("--amplitude", a->amplitude,
                     "Peak motion per joint group in degrees, any of back=,neck=,clavicle=,shoulder=,elbow= "
                     "(default: wobble back=4,neck=8,clavicle=10,shoulder=10,elbow=10; plaid twice that)");
      sub.add_option("--arms", a->arms, "Upper arms: down (75 deg below horizontal) | a (45) | out (10)")
          ->capture_default_str();
      sub.add_option("--layout", a->layout,
                     "Cameras: standard (30 frames of 12 deg, 800x600) | ring36 (36 frames of 10 deg, 1024x768)")
          ->capture_default_str();
      a->frames_opt = sub.add_option("--frames", a->frames, "Number of frames (default: the layout's)");
      a->step_opt = sub.add_option("--step", a->step_deg, "Turntable step per frame, degrees (default: the layout's)");
      a->size_opt = sub.add_option("--size", a->size, "Image size WIDTHxHEIGHT (default: the layout's)");
      sub.add_option("--render", a->render,
                     "ideal (masks by pixel centre) | realistic (supersampled, lit, masks where coverage > 1/2)")
          ->capture_default_str();
      sub.add_option("--seed", a->seed, "Random seed (motion and noise)")->capture_default_str();
      sub.add_option("--noise", a->noise, "none | realistic (mask, colour, calibration and table-angle noise)")
          ->capture_default_str();
      a->calib_opt = sub.add_option("--calib-noise", a->calib_noise,
                                    "Calibration error scale, 1 = 0.5 px principal point and 0.2 deg rotation "
                                    "(default: 1 with --noise realistic, else 0)");
      a->table_opt = sub.add_option("--table-noise", a->table_noise_deg,
                                    "Sigma of each frame's true table angle error, degrees "
                                    "(default: 0.15 with --noise realistic, else 0)");
      sub.add_flag("--json", a->json, "Print the result as JSON");
      sub.add_flag("--quiet", a->quiet, "No progress output");
      return [a] {
        const tt::synth::SynthOptions o = synth_options(*a);
        const auto r = tt::synth::generate(o, a->out, tt::app::cli_job(a->quiet));
        tt::app::end_progress();
        if (a->json) {
          std::cout << r.to_json().dump(2) << "\n";
        } else {
          std::cout << "wrote " << r.folder.string() << ": " << r.subject << ", " << r.motion << ", arms "
                    << tt::synth::arms_name(o.arms) << ", " << tt::synth::layout_name(o.layout) << " layout, "
                    << tt::synth::render_name(o.render) << " render, noise " << r.noise << ", " << r.frames
                    << " frames x " << r.cameras << " cameras (" << o.width << "x" << o.height << "), "
                    << r.triangles << " triangles, " << r.seconds << " s\n";
        }
        return 0;
      };
    });

}  // namespace
