// turntable synth --out DIR [...]: write a synthetic turntable capture with ground truth.
#include <iostream>

#include "app/command.hpp"
#include "core/synth/synth.hpp"

namespace {

/// The shared data folder of this build: $TT_SHARED_DATA, else the compiled default.
std::filesystem::path app_shared_data() { return tt::synth::shared_data_dir(TT_SHARED_DATA_DEFAULT); }

struct SynthArgs {
  std::string out, subject = "mannequin", motion = "wobble", size = "800x600", noise = "none";
  int frames = 30;
  double step_deg = 12.0;
  std::uint64_t seed = 1;
  bool json = false, quiet = false;
};

tt::app::Registrar reg(
    "synth",
    "Write a synthetic turntable capture (mannequin or a real body, small motions, 3 cameras) with ground truth",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<SynthArgs>();
      sub.add_option("--out", a->out, "Output capture folder (new, empty, or a previous synthetic capture)")->required();
      sub.add_option("--subject", a->subject, "mannequin | makehuman | cesiumman")->capture_default_str();
      sub.add_option("--motion", a->motion, "still | wobble | plaid | amc:FILE")->capture_default_str();
      sub.add_option("--frames", a->frames, "Number of frames")->capture_default_str();
      sub.add_option("--step", a->step_deg, "Turntable step per frame, degrees")->capture_default_str();
      sub.add_option("--size", a->size, "Image size WIDTHxHEIGHT")->capture_default_str();
      sub.add_option("--seed", a->seed, "Random seed (motion and noise)")->capture_default_str();
      sub.add_option("--noise", a->noise, "none | realistic")->capture_default_str();
      sub.add_flag("--json", a->json, "Print the result as JSON");
      sub.add_flag("--quiet", a->quiet, "No progress output");
      return [a] {
        tt::synth::SynthOptions o;
        o.subject = tt::synth::parse_subject(a->subject);
        o.motion = tt::synth::parse_motion(a->motion);
        o.frames = a->frames;
        o.step_deg = a->step_deg;
        tt::synth::parse_size(a->size, o.width, o.height);
        o.seed = a->seed;
        o.noise = tt::synth::parse_noise(a->noise);
        o.shared_data = app_shared_data();
        const auto r = tt::synth::generate(o, a->out, tt::app::cli_job(a->quiet));
        tt::app::end_progress();
        if (a->json) {
          std::cout << r.to_json().dump(2) << "\n";
        } else {
          std::cout << "wrote " << r.folder.string() << ": " << r.subject << ", " << r.motion << ", noise " << r.noise
                    << ", " << r.frames << " frames x " << r.cameras << " cameras (" << o.width << "x" << o.height
                    << "), " << r.triangles << " triangles, " << r.seconds << " s\n";
        }
        return 0;
      };
    });

}  // namespace
