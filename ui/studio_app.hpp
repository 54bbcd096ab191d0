#pragma once
// `turntable studio`: the window (or headless) main loop, optionally driven by a script.
#include <stop_token>
#include <string>

namespace tt::ui {

struct StudioArgs {
  std::string path;        // capture or project to open (optional)
  bool headless = false;   // offscreen EGL instead of a window
  std::string script;      // script file (ui/script.hpp)
  std::string screenshot;  // save the frame once the views are shown, then exit
  int width = 1280, height = 800;
  /// Stopped by SIGINT/SIGTERM (a logout, a script's kill): the studio cancels a running job,
  /// waits for it to stop (its finished steps are kept) and closes without asking.
  std::stop_token stop;
};

/// Runs the studio; returns the exit status (0 ok, 1 script failure, 2 bad input, 130 stopped).
int run_studio(const StudioArgs& args);

}  // namespace tt::ui
