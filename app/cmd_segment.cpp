// turntable segment CAPTURE: compute silhouettes and write masks/ (clean plate difference where
// background/<camera>.png exists, else a colour key learned from the image border).
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/command.hpp"
#include "core/capture/capture.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/error.hpp"

namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Every dropped region of a camera: frame, reason, border side, pixels and box [x, y, w, h].
nlohmann::json dropped_json(const std::vector<tt::silhouette::SegmentReport::Camera::Frame>& frames) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& f : frames)
    for (const auto& d : f.dropped)
      out.push_back({{"frame", f.frame},
                     {"reason", tt::silhouette::to_string(d.reason)},
                     {"side", d.side},
                     {"pixels", d.pixels},
                     {"box", {d.box.x, d.box.y, d.box.width, d.box.height}}});
  return out;
}

struct SegmentArgs {
  std::string capture, cameras;
  bool force = false, json = false, quiet = false;
  tt::silhouette::SegmentOptions opt;
};

tt::app::Registrar reg(
    "segment", "Compute silhouette masks (clean plate or blue/green key) and write masks/",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<SegmentArgs>();
      sub.add_option("capture", a->capture, "Capture folder")->required();
      sub.add_option("--cameras", a->cameras, "Comma-separated camera names (default: all)");
      sub.add_flag("--force", a->force, "Recompute cameras that already have masks");
      sub.add_option("--open-px", a->opt.open_px, "Opening radius in pixels (removes specks)")->capture_default_str();
      sub.add_option("--close-px", a->opt.close_px, "Closing radius in pixels (bridges cracks)")->capture_default_str();
      sub.add_option("--max-hole", a->opt.max_hole_fraction,
                     "Fill enclosed holes up to this fraction of the subject's area (-1: all)")
          ->capture_default_str();
      sub.add_option("--threshold", a->opt.diff_threshold, "Clean-plate difference threshold, Lab units (0: automatic)")
          ->capture_default_str();
      sub.add_option("--strip-depth", a->opt.strip_max_depth_fraction,
                     "Drop strips along the image border up to this fraction of the smaller image side deep (0: keep)")
          ->capture_default_str();
      sub.add_option("--max-gap", a->opt.max_component_gap_fraction,
                     "Keep other components only this close to the subject, fraction of the smaller image side (-1: anywhere)")
          ->capture_default_str();
      sub.add_flag("--json", a->json, "Print the report as JSON");
      sub.add_flag("--quiet", a->quiet, "No progress output");
      return [a] {
        const auto cap = tt::capture::read_capture(a->capture);
        std::vector<int> cams;
        for (const auto& name : split_list(a->cameras)) {
          const int c = cap.camera_index(name);
          if (c < 0) tt::input_error(a->capture + ": --cameras: no camera named '" + name + "'");
          cams.push_back(c);
        }
        const auto job = tt::app::cli_job(a->quiet);
        const auto rep = tt::silhouette::segment_capture(cap, cams, a->force, a->opt, job);
        tt::app::end_progress();
        if (a->json) {
          nlohmann::json j;
          j["written"] = rep.written;
          for (const auto& c : rep.cameras)
            j["cameras"].push_back({{"name", c.name},
                                    {"source", tt::silhouette::to_string(c.source)},
                                    {"key", c.key},
                                    {"written", c.written},
                                    {"skipped", c.skipped},
                                    {"mean_area_fraction", c.mean_area_fraction},
                                    {"dropped", dropped_json(c.dropped)}});
          std::cout << j.dump(2) << "\n";
        } else {
          for (const auto& c : rep.cameras) {
            if (c.skipped) {
              std::printf("camera %s: masks present, skipped (use --force to recompute)\n", c.name.c_str());
              continue;
            }
            std::printf("camera %s: %d masks from %s%s%s, subject covers %.1f%% of the image on average\n", c.name.c_str(),
                        c.written, tt::silhouette::to_string(c.source), c.key.empty() ? "" : " colour ",
                        c.key.c_str(), 100.0 * c.mean_area_fraction);
            const std::string drops = tt::silhouette::dropped_summary(c.dropped);
            std::printf("camera %s: dropped %s\n", c.name.c_str(), drops.empty() ? "nothing" : drops.c_str());
          }
          std::printf("%d masks written to %s/masks\n", rep.written, a->capture.c_str());
        }
        return 0;
      };
    });

}  // namespace
