#include "ui/studio_app.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "ui/host.hpp"
#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

int run_studio(const StudioArgs& a) {
  std::vector<ScriptCommand> cmds;
  if (!a.script.empty()) cmds = parse_script(read_file(a.script), a.script);
  if (a.width < 320 || a.height < 240) input_error("--size: at least 320x240");
  std::unique_ptr<Host> host;
  if (a.headless) {
    host = create_headless_host(a.width, a.height);
  } else {
    try {
      host = create_window_host(a.width, a.height, "Turntable Studio");
    } catch (const std::exception& e) {
      input_error(std::string(e.what()) + " (run with --headless for offscreen use)");
    }
  }
  std::fprintf(stderr, "studio: %s\n", host->context().description().c_str());
  Studio studio(*host);
  if (!a.path.empty() && !studio.open(a.path)) {
    if (!cmds.empty() || !a.screenshot.empty() || a.headless)
      input_error("cannot open " + a.path + ": " + (studio.messages().empty() ? "" : studio.messages().back()));
  }
  if (!cmds.empty()) {
    ScriptRunner runner(studio, *host, std::move(cmds), std::cout);
    while (runner.before_frame()) {
      if (a.stop.stop_requested()) studio.terminate();
      if (!studio.frame(runner.capture_target())) break;
      runner.after_frame();
    }
    if (a.stop.stop_requested()) return 130;
    if (runner.failed()) return 1;
    if (a.screenshot.empty()) return 0;
  }
  if (!a.screenshot.empty()) {
    // Draw until the image views show the current frame, then save one frame.
    const auto t0 = std::chrono::steady_clock::now();
    int settled = 0;
    while (settled < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
      if (!studio.frame()) return 0;
      settled = studio.views_ready() || !studio.has_capture() ? settled + 1 : 0;
    }
    cv::Mat img;
    studio.frame(&img);
    save_png(a.screenshot, img);
    std::cout << "screenshot " << a.screenshot << " (" << img.cols << "x" << img.rows << ")" << std::endl;
    return 0;
  }
  if (a.headless) input_error("--headless needs --script or --screenshot (nothing to show)");
  while (studio.frame())
    if (a.stop.stop_requested()) studio.terminate();
  return a.stop.stop_requested() ? 130 : 0;
}

}  // namespace tt::ui
