#include "ui/host.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <stdexcept>

#include <glad/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/render/renderer.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "ui/damage.hpp"
#include "ui/window_context.hpp"

namespace tt::ui {

namespace {

// ImGui's own navigation keys mapped onto GLFW key codes, as imgui_impl_glfw 1.86 does, so the
// headless host and the window host read the same io.KeysDown indices.
void set_glfw_keymap(ImGuiIO& io) {
  io.KeyMap[ImGuiKey_Tab] = GLFW_KEY_TAB;
  io.KeyMap[ImGuiKey_LeftArrow] = GLFW_KEY_LEFT;
  io.KeyMap[ImGuiKey_RightArrow] = GLFW_KEY_RIGHT;
  io.KeyMap[ImGuiKey_UpArrow] = GLFW_KEY_UP;
  io.KeyMap[ImGuiKey_DownArrow] = GLFW_KEY_DOWN;
  io.KeyMap[ImGuiKey_PageUp] = GLFW_KEY_PAGE_UP;
  io.KeyMap[ImGuiKey_PageDown] = GLFW_KEY_PAGE_DOWN;
  io.KeyMap[ImGuiKey_Home] = GLFW_KEY_HOME;
  io.KeyMap[ImGuiKey_End] = GLFW_KEY_END;
  io.KeyMap[ImGuiKey_Insert] = GLFW_KEY_INSERT;
  io.KeyMap[ImGuiKey_Delete] = GLFW_KEY_DELETE;
  io.KeyMap[ImGuiKey_Backspace] = GLFW_KEY_BACKSPACE;
  io.KeyMap[ImGuiKey_Space] = GLFW_KEY_SPACE;
  io.KeyMap[ImGuiKey_Enter] = GLFW_KEY_ENTER;
  io.KeyMap[ImGuiKey_Escape] = GLFW_KEY_ESCAPE;
  io.KeyMap[ImGuiKey_KeyPadEnter] = GLFW_KEY_KP_ENTER;
  io.KeyMap[ImGuiKey_A] = GLFW_KEY_A;
  io.KeyMap[ImGuiKey_C] = GLFW_KEY_C;
  io.KeyMap[ImGuiKey_V] = GLFW_KEY_V;
  io.KeyMap[ImGuiKey_X] = GLFW_KEY_X;
  io.KeyMap[ImGuiKey_Y] = GLFW_KEY_Y;
  io.KeyMap[ImGuiKey_Z] = GLFW_KEY_Z;
}

void setup_imgui() {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is computed, not saved
  io.ConfigFlags |= ImGuiConfigFlags_NavEnableKeyboard;
  ImGui::StyleColorsDark();
  ImGuiStyle& st = ImGui::GetStyle();
  st.WindowRounding = 0;
  st.FrameRounding = 2;
  st.WindowPadding = ImVec2(6, 6);
  st.Colors[ImGuiCol_WindowBg].w = 1.f;  // opaque panels: cheaper for a software rasteriser
}

cv::Mat read_back(int w, int h) {
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  cv::Mat rgba(h, w, CV_8UC4);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr, flipped;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, flipped, 0);  // GL rows go bottom-up
  return flipped;
}

// Renders this frame's ImGui draw data into the bound framebuffer (of the display's size), which
// holds the last frame: only the rectangle where the draw lists changed is cleared and drawn
// (ui/damage.hpp). TT_STUDIO_FULL_REDRAW=1 redraws every frame whole, for comparison.
void render_damaged(DamageTracker& damage) {
  const char* full = std::getenv("TT_STUDIO_FULL_REDRAW");
  if (full && *full && std::string(full) != "0") damage.invalidate();
  ImDrawData& d = *ImGui::GetDrawData();
  const DamageRect r = damage.update(d);
  if (r.empty()) return;
  DamageTracker::clip(d, r);
  const int h = static_cast<int>(d.DisplaySize.y);
  glEnable(GL_SCISSOR_TEST);
  glScissor(static_cast<int>(r.x0), h - static_cast<int>(r.y1), static_cast<int>(r.x1 - r.x0), static_cast<int>(r.y1 - r.y0));
  glClearColor(0.1f, 0.1f, 0.11f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  ImGui_ImplOpenGL3_RenderDrawData(&d);
}

class WindowHost final : public Host {
 public:
  WindowHost(int w, int h, const std::string& title) : ctx_(w, h, title) {
    setup_imgui();
    ImGui_ImplGlfw_InitForOpenGL(ctx_.window(), true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
  }
  ~WindowHost() override {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  render::GlContext& context() override { return ctx_; }
  bool headless() const override { return false; }
  bool open() const override { return !ctx_.should_close(); }
  void request_close() override { ctx_.request_close(); }
  void keep_open() override { glfwSetWindowShouldClose(ctx_.window(), GLFW_FALSE); }
  void wake() override { glfwPostEmptyEvent(); }
  void begin_frame() override {
    wait_or_poll();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    apply_synthetic_input();
    take_reserved_keys([this](int k) {
      return input_.active ? input_.keys_down[static_cast<size_t>(k)] : glfwGetKey(ctx_.window(), k) == GLFW_PRESS;
    });
    ImGui::NewFrame();
  }
  void end_frame(cv::Mat* capture) override {
    ImGui::Render();
    int w, h;
    ctx_.framebuffer_size(w, h);
    if (w <= 0 || h <= 0) return;  // minimised
    // The window's back buffer is undefined after a swap, so the frame is kept in a framebuffer
    // of ours and copied whole into the window.
    if (!ui_fb_ || ui_fb_->width() != w || ui_fb_->height() != h) {
      ui_fb_ = std::make_unique<render::Framebuffer>(w, h, 0);
      damage_.invalidate();
    }
    ui_fb_->bind();
    render_damaged(damage_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, w, h);
    if (capture) {
      glReadBuffer(GL_BACK);
      *capture = read_back(w, h);
    }
    ctx_.swap_buffers();
  }
  std::vector<std::string> take_dropped_paths() override { return ctx_.take_dropped_paths(); }
  void size(int& w, int& h) const override { ctx_.framebuffer_size(w, h); }

 private:
  // Frames drawn without waiting after an event: ImGui updates hover, popups and layout over
  // the next frame or two.
  static constexpr int kFramesAfterEvent = 3;

  void wait_or_poll() {
    last_wait_s_ = 0;
    if (idle_wait_s_ <= 0 || settle_frames_ > 0 || (input_.active && !input_.passive)) {
      glfwPollEvents();
      settle_frames_ = std::max(0, settle_frames_ - 1);
      return;
    }
    const unsigned long before = ctx_.event_count();
    const auto t0 = std::chrono::steady_clock::now();
    glfwWaitEventsTimeout(idle_wait_s_);
    last_wait_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ctx_.event_count() != before) settle_frames_ = kFramesAfterEvent;  // input, not a job's wake-up
  }

  WindowContext ctx_;
  int settle_frames_ = kFramesAfterEvent;
  std::unique_ptr<render::Framebuffer> ui_fb_;
  DamageTracker damage_;
};

class HeadlessHost final : public Host {
 public:
  HeadlessHost(int w, int h) : w_(w), h_(h) {
    ctx_ = render::create_headless_context();
    fb_ = std::make_unique<render::Framebuffer>(w, h, 0);
    setup_imgui();
    ImGuiIO& io = ImGui::GetIO();
    set_glfw_keymap(io);
    io.BackendPlatformName = "turntable_headless";
    if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
      ImGui::DestroyContext();
      throw std::runtime_error("ImGui OpenGL3 backend failed to initialise on the EGL context");
    }
    input_.active = true;
    last_ = std::chrono::steady_clock::now();
  }
  ~HeadlessHost() override {
    ctx_->make_current();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
    fb_.reset();
  }
  render::GlContext& context() override { return *ctx_; }
  bool headless() const override { return true; }
  bool open() const override { return !closed_; }
  void request_close() override { closed_ = true; }
  void keep_open() override { closed_ = false; }
  void wake() override {
    std::lock_guard<std::mutex> g(wake_mutex_);
    woken_ = true;
    wake_cv_.notify_all();
  }
  void begin_frame() override {
    wait_if_passive();
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(static_cast<float>(w_), static_cast<float>(h_));
    io.DisplayFramebufferScale = ImVec2(1, 1);
    const auto now = std::chrono::steady_clock::now();
    io.DeltaTime = std::max(1e-4f, std::chrono::duration<float>(now - last_).count());
    last_ = now;
    ImGui_ImplOpenGL3_NewFrame();
    apply_synthetic_input();
    take_reserved_keys([this](int k) { return input_.keys_down[static_cast<size_t>(k)]; });
    ImGui::NewFrame();
  }
  void end_frame(cv::Mat* capture) override {
    ImGui::Render();
    fb_->bind();
    render_damaged(damage_);
    if (capture) {
      *capture = read_back(w_, h_);
    } else {
      glFinish();  // a frame's cost includes the (software) rasterisation
    }
  }
  std::vector<std::string> take_dropped_paths() override { return {}; }
  void size(int& w, int& h) const override {
    w = w_;
    h = h_;
  }

 private:
  // While a script only waits (for a job, or idle), sleep as the window does in
  // glfwWaitEventsTimeout: until the studio's idle wait ends or a job's progress wakes it.
  void wait_if_passive() {
    last_wait_s_ = 0;
    if (idle_wait_s_ <= 0 || !input_.passive) return;
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(wake_mutex_);
    wake_cv_.wait_for(lock, std::chrono::duration<double>(idle_wait_s_), [this] { return woken_; });
    woken_ = false;
    last_wait_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  int w_, h_;
  bool closed_ = false;
  std::mutex wake_mutex_;
  std::condition_variable wake_cv_;
  bool woken_ = false;
  std::unique_ptr<render::GlContext> ctx_;
  std::unique_ptr<render::Framebuffer> fb_;
  DamageTracker damage_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace

void Host::apply_synthetic_input() {
  if (!input_.active) return;
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = ImVec2(input_.mouse_x, input_.mouse_y);
  for (int i = 0; i < 3; ++i) io.MouseDown[i] = input_.mouse_down[static_cast<size_t>(i)];
  io.MouseWheel += input_.wheel;
  input_.wheel = 0;
  for (size_t k = 0; k < input_.keys_down.size(); ++k) io.KeysDown[k] = input_.keys_down[k];
  io.KeyCtrl = input_.ctrl;
  io.KeyShift = input_.shift;
}

void Host::take_reserved_keys(const std::function<bool(int)>& down) {
  ImGuiIO& io = ImGui::GetIO();
  for (const int k : reserved_) {
    Reserved& r = reserved_state_[k];
    const bool is_down = down(k);
    const bool to_text = io.WantTextInput;  // a text field keeps its cursor keys
    io.KeysDown[k] = to_text && is_down;
    r.first = false;
    r.presses = 0;
    if (!is_down || to_text) {
      r.held_s = -1;
      continue;
    }
    const float t0 = r.held_s, t1 = t0 < 0 ? 0.f : t0 + io.DeltaTime;
    r.first = t0 < 0;
    r.presses = r.first ? 1 : ImGui::CalcTypematicRepeatAmount(t0, t1, io.KeyRepeatDelay, io.KeyRepeatRate);
    r.held_s = t1;
  }
}

bool Host::reserved_pressed(int key, bool repeat) const {
  const auto it = reserved_state_.find(key);
  if (it == reserved_state_.end()) return false;
  return repeat ? it->second.presses > 0 : it->second.first;
}

std::unique_ptr<Host> create_window_host(int width, int height, const std::string& title) {
  return std::make_unique<WindowHost>(width, height, title);
}

std::unique_ptr<Host> create_headless_host(int width, int height) {
  return std::make_unique<HeadlessHost>(width, height);
}

void save_png(const std::string& path, const cv::Mat& bgr) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::vector<uchar> buf;
  if (!cv::imencode(".png", bgr, buf, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw std::runtime_error("cannot encode PNG " + path);
  write_file_atomic(p, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace tt::ui
