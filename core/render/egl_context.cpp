#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <stdexcept>
#include <string>
#include <vector>

#include <glad/gl.h>

#include "core/render/gl_context.hpp"

namespace tt::render {

namespace {

std::string egl_error_string(EGLint e) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
  return buf;
}

class EglContext final : public GlContext {
 public:
  EglContext(EGLDisplay d, EGLContext c, EGLSurface s, std::string provider)
      : dpy_(d), ctx_(c), surf_(s), provider_(std::move(provider)) {}
  ~EglContext() override {
    eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surf_ != EGL_NO_SURFACE) eglDestroySurface(dpy_, surf_);
    eglDestroyContext(dpy_, ctx_);
    // The display is not terminated: other threads may hold contexts on it.
  }
  void make_current() override {
    if (!eglMakeCurrent(dpy_, surf_, surf_, ctx_)) throw std::runtime_error("eglMakeCurrent failed");
  }
  void release_current() override { eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }
  std::string description() const override {
    return "EGL " + provider_ + ": " + current_renderer() + " (" + current_version() + ")";
  }

 private:
  EGLDisplay dpy_;
  EGLContext ctx_;
  EGLSurface surf_;
  std::string provider_;
};

bool has_ext(const char* list, const char* name) {
  if (!list) return false;
  const std::string s = std::string(" ") + list + " ";
  return s.find(std::string(" ") + name + " ") != std::string::npos;
}

std::unique_ptr<GlContext> try_display(EGLDisplay dpy, const std::string& provider, std::string& log) {
  if (dpy == EGL_NO_DISPLAY) {
    log += provider + ": no display; ";
    return nullptr;
  }
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) {
    log += provider + ": eglInitialize " + egl_error_string(eglGetError()) + "; ";
    return nullptr;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    log += provider + ": no desktop OpenGL; ";
    return nullptr;
  }
  const char* exts = eglQueryString(dpy, EGL_EXTENSIONS);
  const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                             EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) || n == 0) {
    const EGLint any_attr[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(dpy, any_attr, &cfg, 1, &n) || n == 0) cfg = nullptr;
  }
  if (!cfg && !has_ext(exts, "EGL_KHR_no_config_context")) {
    log += provider + ": no usable config; ";
    return nullptr;
  }
  EGLContext ctx = EGL_NO_CONTEXT;
  for (auto [ma, mi] : {std::pair{4, 5}, std::pair{4, 3}, std::pair{3, 3}}) {
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, ma, EGL_CONTEXT_MINOR_VERSION, mi,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    ctx = eglCreateContext(dpy, cfg ? cfg : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, ctx_attr);
    if (ctx != EGL_NO_CONTEXT) break;
  }
  if (ctx == EGL_NO_CONTEXT) {
    log += provider + ": eglCreateContext " + egl_error_string(eglGetError()) + "; ";
    return nullptr;
  }
  EGLSurface surf = EGL_NO_SURFACE;
  if (!has_ext(exts, "EGL_KHR_surfaceless_context") && cfg) {
    const EGLint pb[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    surf = eglCreatePbufferSurface(dpy, cfg, pb);
  }
  if (!eglMakeCurrent(dpy, surf, surf, ctx)) {
    log += provider + ": eglMakeCurrent " + egl_error_string(eglGetError()) + "; ";
    eglDestroyContext(dpy, ctx);
    return nullptr;
  }
  if (load_gl(reinterpret_cast<void* (*)(const char*)>(eglGetProcAddress)) < 33) {
    log += provider + ": OpenGL older than 3.3; ";
    eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy, ctx);
    return nullptr;
  }
  return std::make_unique<EglContext>(dpy, ctx, surf, provider);
}

}  // namespace

std::unique_ptr<GlContext> create_headless_context() {
  std::string log;
  const char* client_exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display && has_ext(client_exts, "EGL_MESA_platform_surfaceless")) {
    if (auto c = try_display(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                             "surfaceless", log))
      return c;
  }
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  if (get_platform_display && query_devices && has_ext(client_exts, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devs[16];
    EGLint nd = 0;
    if (query_devices(16, devs, &nd)) {
      for (EGLint i = 0; i < nd; ++i)
        if (auto c = try_display(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devs[i], nullptr),
                                 "device " + std::to_string(i), log))
          return c;
    }
  }
  if (auto c = try_display(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default display", log)) return c;
  throw std::runtime_error("no headless OpenGL context could be created (" + log + ")");
}

int load_gl(void* (*get_proc)(const char*)) {
  const int v = gladLoadGL(reinterpret_cast<GLADloadfunc>(get_proc));
  return GLAD_VERSION_MAJOR(v) * 10 + GLAD_VERSION_MINOR(v);
}

std::string current_renderer() {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s ? s : "?";
}
std::string current_version() {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return s ? s : "?";
}

}  // namespace tt::render
