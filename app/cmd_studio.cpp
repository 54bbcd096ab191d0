// turntable studio [CAPTURE|PROJECT]: the operator's desktop application (ui/), also headless.
#include <cstdio>

#include "app/command.hpp"
#include "core/util/error.hpp"
#include "ui/studio_app.hpp"

namespace {
tt::app::Registrar reg(
    "studio", "Open the studio (GLFW + ImGui) on a capture or project; --headless renders offscreen through EGL",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<tt::ui::StudioArgs>();
      auto size = std::make_shared<std::string>("1280x800");
      sub.add_option("path", a->path, "Capture folder (its project is created next to it) or project folder");
      sub.add_flag("--headless", a->headless, "Render offscreen through EGL (no window)");
      sub.add_option("--script", a->script, "Drive the studio with a script (see ui/script.hpp)");
      sub.add_option("--screenshot", a->screenshot, "Save a PNG of the studio once its views are shown, then exit");
      sub.add_option("--size", *size, "Window or framebuffer size WIDTHxHEIGHT");
      return [a, size] {
        if (std::sscanf(size->c_str(), "%dx%d", &a->width, &a->height) != 2)
          tt::input_error("--size: expected WIDTHxHEIGHT, got '" + *size + "'");
        a->stop = tt::app::interrupt_token();
        return tt::ui::run_studio(*a);
      };
    });
}  // namespace
