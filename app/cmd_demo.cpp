// turntable demo: generate the built-in demo capture once (mannequin, wobble), reconstruct it,
// print the figures that matter, and open the studio when a display exists.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/command.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/settings.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"

namespace {
namespace fs = std::filesystem;

fs::path cache_dir() {
  if (const char* e = std::getenv("TT_CACHE_DIR"); e && *e) return e;
  return fs::path(TT_SOURCE_DIR) / ".cache";
}

struct Args {
  int frames = 30, iterations = tt::pipeline::ProjectSettings{}.iterations;
  std::string size = "800x600";
  bool no_studio = false, quiet = false, json = false;
};

tt::app::Registrar reg(
    "demo", "Generate the built-in demo capture (once), reconstruct it, print held-out Jaccard, ground-truth distance and time; opens the studio when $DISPLAY is set",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<Args>();
      sub.add_option("--frames", a->frames, "Frames of the demo capture")->check(CLI::Range(2, 360))->capture_default_str();
      sub.add_option("--size", a->size, "Image size WxH")->capture_default_str();
      const tt::pipeline::SettingDef& it = *tt::pipeline::find_setting("iterations");  // its help and range
      sub.add_option("--" + it.flag, a->iterations, it.help)
          ->check(CLI::Range(static_cast<int>(it.min), static_cast<int>(it.max)))
          ->default_str(it.get(tt::pipeline::ProjectSettings{}).dump());
      sub.add_flag("--no-studio", a->no_studio, "Do not open the studio even when a display exists");
      sub.add_flag("--json", a->json, "Print report.json");
      sub.add_flag("-q,--quiet", a->quiet, "No progress output");
      return [a] {
        tt::synth::SynthOptions so;
        so.frames = a->frames;
        tt::synth::parse_size(a->size, so.width, so.height);
        so.shared_data = tt::synth::shared_data_dir(TT_SHARED_DATA_DEFAULT);
        const fs::path cap = cache_dir() / ("demo_" + std::to_string(so.frames) + "f_" + a->size);
        const auto ctx = tt::app::cli_job(a->quiet);
        if (!fs::exists(cap / "capture.json")) {
          std::fprintf(stderr, "generating the demo capture in %s\n", cap.string().c_str());
          tt::synth::generate(so, cap, ctx);
        } else {
          std::fprintf(stderr, "using the demo capture in %s\n", cap.string().c_str());
        }
        tt::pipeline::ProjectSettings s;
        s.iterations = a->iterations;
        const fs::path dir = fs::path(cap.string() + ".project");
        const auto project = tt::pipeline::create_project(dir, cap, s);
        tt::pipeline::ReconstructOptions o;
        o.settings = s;
        const auto r = tt::pipeline::reconstruct(project, o, ctx);
        tt::app::end_progress();
        if (a->json) std::cout << r.dump(2) << "\n";
        const auto& h = r["heldout_jaccard"];
        const auto& d = r["ground_truth"]["distance_mm"];
        std::printf("\n%-34s %10s %10s\n", "demo (mannequin, wobble)", "SFS", "refined");
        std::printf("%-34s %10.3f %10.3f\n", "held-out Jaccard (camera H)", h["sfs"].get<double>(), h["refined"].get<double>());
        std::printf("%-34s %10.1f %10.1f\n", "GT -> model, mean, area-weighted (mm)", d["sfs"]["gt_to_model"]["mean"].get<double>(),
                    d["refined"]["gt_to_model"]["mean"].get<double>());
        std::printf("%-34s %10.1f %10.1f\n", "GT -> model, p90, area-weighted (mm)", d["sfs"]["gt_to_model"]["p90"].get<double>(),
                    d["refined"]["gt_to_model"]["p90"].get<double>());
        std::printf("%-34s %21.1f\n", "total time (s)", r["timing_s"]["total"].get<double>());
        std::printf("project: %s (model.glb, report.json, plots/)\n", project.root.string().c_str());
        const char* display = std::getenv("DISPLAY");
        if (!a->no_studio && display && *display) {
          std::fflush(stdout);
          const std::string self = fs::read_symlink("/proc/self/exe").string();
          execl(self.c_str(), self.c_str(), "studio", project.root.c_str(), static_cast<char*>(nullptr));
          std::perror("cannot start the studio");
          return 1;
        }
        return 0;
      };
    });
}  // namespace
