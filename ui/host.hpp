#pragma once
// Where the studio draws: a GLFW window or an offscreen EGL framebuffer (headless mode). Both
// drive Dear ImGui with its OpenGL3 backend; the window host adds the GLFW backend, the headless
// host feeds ImGuiIO itself. Synthetic input (scripts, tests) overrides ImGuiIO in both.
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/render/gl_context.hpp"

namespace tt::ui {

/// Mouse and keyboard state a script sets; applied to ImGuiIO at the start of every frame while
/// `active`. Keys are GLFW key codes (the studio's ImGuiIO.KeyMap uses them in both hosts).
struct SyntheticInput {
  bool active = false;
  float mouse_x = -1, mouse_y = -1;
  std::array<bool, 3> mouse_down{};
  float wheel = 0;                    // consumed by the next frame
  std::array<bool, 512> keys_down{};
  bool ctrl = false, shift = false;
  bool passive = false;  // the script only waits (for a job): the window paces itself as in use
};

class Host {
 public:
  virtual ~Host() = default;
  virtual render::GlContext& context() = 0;
  virtual bool headless() const = 0;
  /// False once the operator closed the window (or request_close was called).
  virtual bool open() const = 0;
  virtual void request_close() = 0;
  /// Takes back a close request (the studio asks first while a job runs).
  virtual void keep_open() = 0;
  /// Polls events, starts the backends' frame and calls ImGui::NewFrame.
  virtual void begin_frame() = 0;
  /// ImGui::Render, draws the frame, presents it. When `capture` is given it receives the whole
  /// frame as BGR, row 0 at the top.
  virtual void end_frame(cv::Mat* capture = nullptr) = 0;
  virtual std::vector<std::string> take_dropped_paths() = 0;
  /// How long the next begin_frame may wait for an event before drawing (0: draw at once). A
  /// window sleeps in glfwWaitEventsTimeout and, after an event, draws a few frames without
  /// waiting (ImGui settles hover and popups over a frame or two); the headless host never waits.
  void set_idle_wait(double seconds) { idle_wait_s_ = seconds; }
  /// Ends a wait from any thread (a job's progress or end).
  virtual void wake() {}
  /// Seconds the last begin_frame slept waiting for an event (not part of a frame's cost).
  double last_wait_s() const { return last_wait_s_; }
  virtual void size(int& w, int& h) const = 0;

  SyntheticInput& input() { return input_; }

  /// Keys the studio owns (frame keys, Space): removed from ImGui's input before every frame so
  /// that its keyboard navigation never moves focus or presses a button with them; passed on
  /// only while a text field has the keyboard.
  void set_reserved_keys(std::vector<int> keys) { reserved_ = std::move(keys); }
  /// Whether a reserved key was pressed this frame (with key repeat when `repeat`).
  bool reserved_pressed(int key, bool repeat) const;

 protected:
  void apply_synthetic_input();
  /// Between the backends' frame start and ImGui::NewFrame: `down(key)` is the key's real state.
  void take_reserved_keys(const std::function<bool(int)>& down);
  SyntheticInput input_;
  double idle_wait_s_ = 0, last_wait_s_ = 0;

 private:
  struct Reserved {
    float held_s = -1;  // how long it has been down (-1: up)
    int presses = 0;    // this frame, counting repeats
    bool first = false; // went down this frame
  };
  std::vector<int> reserved_;
  std::map<int, Reserved> reserved_state_;
};

/// A visible GLFW window; throws std::runtime_error when no display or GL is available.
std::unique_ptr<Host> create_window_host(int width, int height, const std::string& title);
/// An offscreen EGL context and framebuffer of the given size; synthetic input is always active.
std::unique_ptr<Host> create_headless_host(int width, int height);

/// Saves a BGR image as PNG atomically (temporary file, then rename).
void save_png(const std::string& path, const cv::Mat& bgr);

}  // namespace tt::ui
