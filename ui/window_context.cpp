#include "ui/window_context.hpp"

#include <stdexcept>

#include <GLFW/glfw3.h>

namespace tt::ui {

namespace {
std::string g_glfw_error;
void on_glfw_error(int code, const char* what) { g_glfw_error = std::to_string(code) + " " + (what ? what : ""); }

WindowContext::Events* events_of(GLFWwindow* w) { return static_cast<WindowContext::Events*>(glfwGetWindowUserPointer(w)); }

void on_drop(GLFWwindow* w, int count, const char** paths) {
  auto* e = events_of(w);
  if (!e) return;
  for (int i = 0; i < count; ++i) e->dropped.emplace_back(paths[i]);
  ++e->count;
}

// Every input or window event counts (ImGui's GLFW backend, installed after these, chains to them).
void count(GLFWwindow* w) {
  if (auto* e = events_of(w)) ++e->count;
}
void on_cursor(GLFWwindow* w, double, double) { count(w); }
void on_button(GLFWwindow* w, int, int, int) { count(w); }
void on_scroll(GLFWwindow* w, double, double) { count(w); }
void on_key(GLFWwindow* w, int, int, int, int) { count(w); }
void on_char(GLFWwindow* w, unsigned) { count(w); }
void on_focus(GLFWwindow* w, int) { count(w); }
void on_size(GLFWwindow* w, int, int) { count(w); }
void on_refresh(GLFWwindow* w) { count(w); }
}  // namespace

WindowContext::WindowContext(int width, int height, const std::string& title) {
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) throw std::runtime_error("cannot initialise GLFW (no display?): " + g_glfw_error);
  for (auto [ma, mi] : {std::pair{4, 5}, std::pair{4, 3}, std::pair{3, 3}}) {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, ma);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, mi);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (window_) break;
  }
  if (!window_) {
    glfwTerminate();
    throw std::runtime_error("cannot create an OpenGL 3.3+ core window: " + g_glfw_error);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(0);  // the studio paces itself; vsync would hide frame times
  gl_version_ = render::load_gl(reinterpret_cast<void* (*)(const char*)>(glfwGetProcAddress));
  if (gl_version_ < 33) {
    glfwDestroyWindow(window_);
    glfwTerminate();
    throw std::runtime_error("the window's OpenGL is older than 3.3");
  }
  glfwSetWindowUserPointer(window_, &events_);
  glfwSetDropCallback(window_, on_drop);
  glfwSetCursorPosCallback(window_, on_cursor);
  glfwSetMouseButtonCallback(window_, on_button);
  glfwSetScrollCallback(window_, on_scroll);
  glfwSetKeyCallback(window_, on_key);
  glfwSetCharCallback(window_, on_char);
  glfwSetWindowFocusCallback(window_, on_focus);
  glfwSetCursorEnterCallback(window_, on_focus);
  glfwSetFramebufferSizeCallback(window_, on_size);
  glfwSetWindowRefreshCallback(window_, on_refresh);
}

WindowContext::~WindowContext() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

void WindowContext::make_current() { glfwMakeContextCurrent(window_); }
void WindowContext::release_current() { glfwMakeContextCurrent(nullptr); }
std::string WindowContext::description() const {
  return "GLFW window: " + render::current_renderer() + " (" + render::current_version() + ")";
}
bool WindowContext::should_close() const { return glfwWindowShouldClose(window_); }
void WindowContext::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void WindowContext::swap_buffers() { glfwSwapBuffers(window_); }
void WindowContext::framebuffer_size(int& w, int& h) const { glfwGetFramebufferSize(window_, &w, &h); }
std::vector<std::string> WindowContext::take_dropped_paths() {
  std::vector<std::string> out;
  out.swap(events_.dropped);
  return out;
}

}  // namespace tt::ui
