// turntable check CAPTURE: validate a capture folder and print its summary.
#include <iostream>

#include "app/command.hpp"
#include "core/capture/capture.hpp"
#include "core/silhouette/input_sanity.hpp"

namespace {
tt::app::Registrar reg("check", "Validate a capture folder and print a summary (cameras, frames, masks, turntable motion)",
                       [](CLI::App& sub) -> tt::app::RunFn {
                         auto path = std::make_shared<std::string>();
                         auto json = std::make_shared<bool>(false);
                         sub.add_option("capture", *path, "Capture folder")->required();
                         sub.add_flag("--json", *json, "Print the summary as JSON");
                         return [path, json] {
                           const auto cap = tt::capture::read_capture(*path);
                           tt::capture::validate_images(cap);
                           // Input sanity on the cameras that have masks (others are segmented by reconstruct).
                           std::vector<int> masked;
                           for (size_t c = 0; c < cap.cameras.size(); ++c)
                             if (cap.has_masks(static_cast<int>(c))) masked.push_back(static_cast<int>(c));
                           const auto found = tt::silhouette::check_input(cap, masked, [&](int c, int t) { return cap.load_mask(c, t); });
                           auto s = tt::capture::summarise(cap);
                           s["warnings"] = found.warnings;
                           if (*json) std::cout << s.dump(2) << "\n";
                           else std::cout << tt::capture::summary_text(s);
                           if (!*json)
                             for (const auto& w : found.warnings) std::cout << "warning: " << w << "\n";
                           return 0;
                         };
                       });
}  // namespace
