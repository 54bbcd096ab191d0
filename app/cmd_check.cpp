// turntable check CAPTURE: validate a capture folder and print its summary.
#include <iostream>

#include "app/command.hpp"
#include "core/capture/capture.hpp"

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
                           const auto s = tt::capture::summarise(cap);
                           if (*json) std::cout << s.dump(2) << "\n";
                           else std::cout << tt::capture::summary_text(s);
                           return 0;
                         };
                       });
}  // namespace
