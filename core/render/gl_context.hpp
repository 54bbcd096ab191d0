#pragma once
// One GL context abstraction (Polyscope-style engine with interchangeable providers): a headless
// EGL context here, and the studio's GLFW window context in ui/window_context.*. Both give an
// OpenGL 4.5 core context (3.3 at least) with the glad loader initialised.
#include <memory>
#include <string>

namespace tt::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void make_current() = 0;
  virtual void release_current() = 0;
  /// "provider: GL_RENDERER (GL_VERSION)".
  virtual std::string description() const = 0;
};

/// Headless EGL: the surfaceless Mesa platform first, then the EGL device platform, then the
/// default display. The context is current on the calling thread when returned.
/// Throws std::runtime_error (with what was tried) when no context can be made.
std::unique_ptr<GlContext> create_headless_context();

/// Loads GL function pointers with the given proc-address function (once per process is enough
/// for one driver; safe to call again). Returns the GL version as major*10+minor.
int load_gl(void* (*get_proc)(const char*));

/// GL_RENDERER / GL_VERSION strings of the current context.
std::string current_renderer();
std::string current_version();

}  // namespace tt::render
