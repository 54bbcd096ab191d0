#pragma once
// The studio's GLFW window as a render::GlContext (ARCHITECTURE.md: one GL abstraction with
// interchangeable providers; the headless EGL provider lives in core/render). OpenGL 4.5 core,
// falling back to 4.3 and 3.3; the glad loader is initialised through glfwGetProcAddress.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/render/gl_context.hpp"

struct GLFWwindow;

namespace tt::ui {

class WindowContext final : public render::GlContext {
 public:
  /// Creates a visible window (throws std::runtime_error naming what failed: no display, no GL).
  WindowContext(int width, int height, const std::string& title);
  ~WindowContext() override;
  WindowContext(const WindowContext&) = delete;
  WindowContext& operator=(const WindowContext&) = delete;

  void make_current() override;
  void release_current() override;
  std::string description() const override;

  GLFWwindow* window() const { return window_; }
  bool should_close() const;
  void request_close();
  void swap_buffers();
  /// Framebuffer size in pixels.
  void framebuffer_size(int& w, int& h) const;
  /// Paths dropped onto the window since the last call.
  std::vector<std::string> take_dropped_paths();
  int gl_version() const { return gl_version_; }
  /// Input and window events (mouse, keys, focus, resize, drops) received so far.
  unsigned long event_count() const { return events_.count; }

  struct Events {
    std::vector<std::string> dropped;
    unsigned long count = 0;
  };

 private:
  GLFWwindow* window_ = nullptr;
  int gl_version_ = 0;
  Events events_;
};

}  // namespace tt::ui
