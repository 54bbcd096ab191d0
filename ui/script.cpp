#include "ui/script.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sys/syscall.h>
#include <unistd.h>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include "core/util/error.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {

// name -> (min args, max args)
const std::map<std::string, std::pair<int, int>>& arity() {
  static const std::map<std::string, std::pair<int, int>> a = {
      {"open", {1, 1}},          {"frame", {1, 1}},        {"play", {0, 0}},
      {"pause", {0, 0}},         {"key", {1, 1}},          {"select_joint", {1, 1}},
      {"drag_joint_image", {3, 3}}, {"drag_joint_3d", {2, 2}}, {"undo", {0, 0}},
      {"redo", {0, 0}},          {"shading", {1, 1}},      {"move_mode", {1, 1}},      {"start_job", {1, 1}},
      {"wait_ms", {1, 1}},       {"wait_frames", {1, 1}},  {"wait_job", {0, 1}},
      {"cancel_job", {0, 0}},    {"assert_job_stopped_within_ms", {1, 1}},
      {"assert_job_state", {1, 1}}, {"screenshot", {1, 1}}, {"print_joint", {1, 1}},
      {"set_setting", {2, 2}},   {"print_stale", {0, 0}},
      {"print_frame_times", {0, 0}}, {"reset_frame_times", {0, 0}}, {"quit", {0, 0}},
      {"focus_item", {2, 2}},    {"assert_focus", {2, 2}}, {"assert_frame", {1, 1}},
      {"assert_playing", {1, 1}}, {"confirm", {1, 1}},     {"assert_no_question", {0, 0}},
      {"reset_skeleton", {0, 0}}, {"ask_cancel_job", {0, 0}}, {"close_window", {0, 0}},
      {"wait_closed", {1, 1}},   {"wait_file", {2, 2}},     {"assert_source", {1, 1}},   {"export_option", {2, 2}}, {"export", {0, 0}},
      // joint placement (issue 24, item 2)
      {"mirror", {1, 1}},        {"snap", {1, 1}},          {"print_joints", {0, 0}},
      {"new_capture", {0, 0}},   {"new_capture_set", {2, 2}}, {"new_capture_page", {1, 1}},
      {"new_capture_run", {1, 2}}, {"new_capture_wait", {0, 1}},
      // mask painting (issue 23, item 6)
      {"mask_mode", {1, 1}},     {"brush", {1, 1}},         {"paint", {3, 41}},          {"erase", {3, 41}},
      {"mask_undo", {0, 0}},     {"mask_redo", {0, 0}},     {"mask_save", {0, 0}},       {"print_mask", {1, 1}},
      // results and the idle studio (issue 24, item 6)
      {"plot", {1, 1}},          {"hover_plot", {1, 1}},    {"print_plot", {0, 0}},      {"idle", {1, 1}},
      {"print_job", {0, 0}}};
  return a;
}

int key_code(const std::string& k) {
  if (k == "left") return GLFW_KEY_LEFT;
  if (k == "right") return GLFW_KEY_RIGHT;
  if (k == "space") return GLFW_KEY_SPACE;
  if (k == "home") return GLFW_KEY_HOME;
  if (k == "end") return GLFW_KEY_END;
  if (k == "[") return GLFW_KEY_LEFT_BRACKET;
  if (k == "]") return GLFW_KEY_RIGHT_BRACKET;
  if (k == "ctrl+z") return GLFW_KEY_Z;
  if (k == "ctrl+y") return GLFW_KEY_Y;
  return -1;
}

double number(const ScriptCommand& c, size_t i, const std::string& where) {
  try {
    size_t used = 0;
    const double v = std::stod(c.args.at(i), &used);
    if (used != c.args[i].size()) throw std::invalid_argument("trailing");
    return v;
  } catch (const std::exception&) {
    input_error(where + ":" + std::to_string(c.line) + ": " + c.name + ": expected a number, got '" + c.args.at(i) + "'");
  }
}

// CPU seconds of the threads that draw the studio: this (UI) thread and the software
// rasteriser's threads (Mesa names them "llvmpipe-N"); jobs' threads are not counted.
double drawing_cpu_s() {
  double total = 0;
  const long hz = sysconf(_SC_CLK_TCK);
  const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    std::ifstream f(e.path() / "stat");
    std::string line;
    std::getline(f, line);
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string comm = line.substr(open + 1, close - open - 1);
    const bool ui = std::stol(e.path().filename().string()) == self;
    if (!ui && comm.rfind("llvmpipe", 0) != 0) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    total += (utime + stime) / static_cast<double>(hz);
  }
  return total;
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string one;
  f >> one;
  return one.empty() ? "?" : one;
}

// The ImGui id of a widget submitted directly in a top-level window (a button's label).
ImGuiID item_id(const std::string& window, const std::string& label) {
  ImGuiWindow* w = ImGui::FindWindowByName(window.c_str());
  return w ? ImHashStr(label.c_str(), 0, w->ID) : 0;
}

constexpr int kDragSteps = 8;
constexpr double kReadyTimeoutS = 20;

}  // namespace

std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& where) {
  std::vector<ScriptCommand> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ls(line);
    ScriptCommand c;
    c.line = n;
    if (!(ls >> c.name)) continue;
    for (std::string a; ls >> a;) c.args.push_back(a);
    auto it = arity().find(c.name);
    if (it == arity().end()) input_error(where + ":" + std::to_string(n) + ": unknown command '" + c.name + "'");
    const int na = static_cast<int>(c.args.size());
    if (na < it->second.first || na > it->second.second)
      input_error(where + ":" + std::to_string(n) + ": " + c.name + " takes " + std::to_string(it->second.first) +
                  (it->second.first == it->second.second ? "" : std::string("-") + std::to_string(it->second.second)) + " argument(s)");
    if (c.name == "key" && key_code(c.args[0]) < 0)
      input_error(where + ":" + std::to_string(n) + ": key: expected left|right|space|home|end|[|]|ctrl+z|ctrl+y");
    if ((c.name == "mirror" && c.args[0] != "left_to_right" && c.args[0] != "right_to_left") ||
        (c.name == "snap" && c.args[0] != "on" && c.args[0] != "off") ||
        (c.name == "confirm" && c.args[0] != "yes" && c.args[0] != "no") ||
        (c.name == "assert_playing" && c.args[0] != "true" && c.args[0] != "false"))
      input_error(where + ":" + std::to_string(n) + ": " + c.name + ": unexpected '" + c.args[0] + "'");
    for (const char* numeric : {"frame", "wait_ms", "wait_frames", "wait_job", "assert_job_stopped_within_ms", "assert_frame",
                                "wait_closed", "hover_plot", "idle"})
      if (c.name == numeric && !c.args.empty()) number(c, 0, where);
    if (c.name == "drag_joint_image") number(c, 1, where), number(c, 2, where);
    if (c.name == "wait_file") number(c, 1, where);
    if (c.name == "drag_joint_3d") number(c, 0, where), number(c, 1, where);
    if (c.name == "brush") number(c, 0, where);
    if (c.name == "paint" || c.name == "erase") {
      if (c.args.size() % 2 == 0) input_error(where + ":" + std::to_string(n) + ": " + c.name + ": expected CAMERA U V [U V ...]");
      for (size_t i = 1; i < c.args.size(); ++i) number(c, i, where);
    }
    out.push_back(std::move(c));
  }
  return out;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

ScriptRunner::ScriptRunner(Studio& studio, Host& host, std::vector<ScriptCommand> commands, std::ostream& out)
    : studio_(studio), host_(host), cmds_(std::move(commands)), out_(out) {
  host_.input().active = true;
  phase_start_ = Clock::now();
}

void ScriptRunner::fail(const std::string& why) {
  const auto& c = cmds_[pc_];
  error_ = "script line " + std::to_string(c.line) + " (" + c.name + "): " + why;
  out_ << error_ << std::endl;
}

void ScriptRunner::next() {
  ++pc_;
  phase_ = 0;
  phase_start_ = Clock::now();
}

bool ScriptRunner::drag(const std::string& view, double dx, double dy) {
  SyntheticInput& in = host_.input();
  const int handle = studio_.selected_handle();
  if (phase_ == 0) {
    if (handle < 0) {
      fail("no joint selected (select_joint NAME first)");
      return false;
    }
    const auto p = studio_.joint_on_screen(view, handle);
    if (!p) {
      fail("the selected joint is not visible in view '" + view + "'");
      return false;
    }
    drag_x0_ = p->x();
    drag_y0_ = p->y();
    in.mouse_x = static_cast<float>(drag_x0_);
    in.mouse_y = static_cast<float>(drag_y0_);
    in.mouse_down[0] = false;
  } else if (phase_ == 1) {
    in.mouse_down[0] = true;
  } else if (phase_ <= 1 + kDragSteps) {
    const double f = static_cast<double>(phase_ - 1) / kDragSteps;
    in.mouse_x = static_cast<float>(drag_x0_ + f * dx);
    in.mouse_y = static_cast<float>(drag_y0_ + f * dy);
  } else if (phase_ == 2 + kDragSteps) {
    in.mouse_down[0] = false;
  } else {
    in.mouse_x = in.mouse_y = -1;  // move away so nothing stays hovered
    next();
    return true;
  }
  ++phase_;
  return true;
}

bool ScriptRunner::before_frame() {
  want_capture_ = false;
  if (!error_.empty()) return false;
  for (;;) {
    if (pc_ >= cmds_.size()) return false;
    const ScriptCommand& c = cmds_[pc_];
    const double elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - phase_start_).count();
    const std::string& n = c.name;
    host_.input().passive = n == "wait_job" || n == "idle";
    if (n == "open" || n == "frame") {
      if (phase_ == 0) {
        if (n == "open" && !studio_.open(c.args[0])) {
          fail("cannot open " + c.args[0] + (studio_.messages().empty() ? "" : ": " + studio_.messages().back()));
          return false;
        }
        if (n == "frame") studio_.set_frame(static_cast<int>(std::stod(c.args[0])));
        phase_ = 1;
        phase_start_ = Clock::now();
        return true;  // at least one frame before the views can be ready
      }
      if (studio_.views_ready()) {
        next();
        continue;
      }
      if (elapsed_ms > kReadyTimeoutS * 1000) {
        fail("the image views did not load");
        return false;
      }
      return true;
    }
    if (n == "play" || n == "pause") {
      studio_.set_playing(n == "play");
      next();
      continue;
    }
    if (n == "key") {
      SyntheticInput& in = host_.input();
      const int k = key_code(c.args[0]);
      if (phase_ == 0) {
        in.keys_down[static_cast<size_t>(k)] = true;
        in.ctrl = c.args[0].rfind("ctrl+", 0) == 0;
        phase_ = 1;
        return true;
      }
      in.keys_down[static_cast<size_t>(k)] = false;
      in.ctrl = false;
      next();
      return true;
    }
    if (n == "select_joint") {
      if (!studio_.select_joint(c.args[0])) {
        fail("no joint or bone named '" + c.args[0] + "'");
        return false;
      }
      next();
      return true;  // draw once so the selection's screen positions exist
    }
    if (n == "drag_joint_image") return drag(c.args[0], std::stod(c.args[1]), std::stod(c.args[2]));
    if (n == "drag_joint_3d") return drag("3d", std::stod(c.args[0]), std::stod(c.args[1]));
    if (n == "undo" || n == "redo") {
      if (n == "undo" ? !studio_.editor().undo() : !studio_.editor().redo()) {
        fail("nothing to " + n);
        return false;
      }
      next();
      continue;
    }
    if (n == "shading") {
      const std::string& m = c.args[0];
      if (m == "shaded") studio_.set_shading(Shading::kShaded);
      else if (m == "textured") studio_.set_shading(Shading::kTextured);
      else if (m == "weights") studio_.set_shading(Shading::kBoneWeights);
      else if (m == "distance") studio_.set_shading(Shading::kDistanceToGt);
      else {
        fail("unknown shading '" + m + "'");
        return false;
      }
      next();
      continue;
    }
    if (n == "move_mode") {
      if (c.args[0] == "ik") studio_.set_move_mode(MoveMode::kIk);
      else if (c.args[0] == "lengths") studio_.set_move_mode(MoveMode::kOffset);
      else {
        fail("move_mode: expected ik or lengths");
        return false;
      }
      next();
      continue;
    }
    if (n == "start_job") {
      if (!studio_.start_job(c.args[0])) {
        fail(studio_.messages().empty() ? "cannot start" : studio_.messages().back());
        return false;
      }
      out_ << "job " << c.args[0] << " started" << std::endl;
      next();
      return true;
    }
    if (n == "wait_ms") {
      if (elapsed_ms >= std::stod(c.args[0])) {
        next();
        continue;
      }
      return true;
    }
    if (n == "wait_frames") {
      if (phase_ >= static_cast<int>(std::stod(c.args[0]))) {
        next();
        continue;
      }
      ++phase_;
      return true;
    }
    if (n == "wait_job") {
      if (!studio_.jobs().running()) {
        if (phase_++ == 0) return true;  // one frame to take in the job's results and messages
        next();
        continue;
      }
      if (!c.args.empty() && elapsed_ms > std::stod(c.args[0])) {
        fail("the job still runs after " + c.args[0] + " ms");
        return false;
      }
      return true;
    }
    if (n == "cancel_job") {
      cancel_time_ = Clock::now();
      studio_.jobs().cancel();
      next();
      return true;
    }
    if (n == "assert_job_stopped_within_ms") {
      const double limit = std::stod(c.args[0]);
      if (studio_.jobs().running()) {
        if (elapsed_ms > std::max(2000.0, 4 * limit)) {
          fail("the job did not stop");
          return false;
        }
        return true;
      }
      const JobStatus st = studio_.jobs().status();
      if (!st.stop_latency_s) {
        fail(std::string("the job was not cancelled (state ") + job_state_name(st.state) + ")");
        return false;
      }
      out_ << "job " << st.name << " stopped " << std::fixed << std::setprecision(1) << 1000 * *st.stop_latency_s
           << " ms after cancel (state " << job_state_name(st.state) << ")" << std::endl;
      if (1000 * *st.stop_latency_s > limit) {
        fail("stopped after " + std::to_string(1000 * *st.stop_latency_s) + " ms, more than " + c.args[0]);
        return false;
      }
      next();
      continue;
    }
    if (n == "assert_job_state") {
      const std::string got = job_state_name(studio_.jobs().status().state);
      if (got != c.args[0]) {
        fail("job state is " + got + ", expected " + c.args[0] +
             (studio_.jobs().status().error.empty() ? "" : " (" + studio_.jobs().status().error + ")"));
        return false;
      }
      next();
      continue;
    }
    if (n == "screenshot") {
      capture_path_ = c.args[0];
      want_capture_ = true;
      next();
      return true;
    }
    if (n == "set_setting") {
      if (!studio_.set_setting(c.args[0], c.args[1])) {
        fail(studio_.messages().empty() ? "cannot set " + c.args[0] : studio_.messages().back());
        return false;
      }
      out_ << "setting " << c.args[0] << " " << c.args[1] << std::endl;
      next();
      continue;
    }
    if (n == "print_stale") {
      out_ << "stale";
      for (const auto& s : studio_.stale_steps()) out_ << " " << s;
      out_ << std::endl;
      next();
      continue;
    }
    if (int r = step_joints(c); r >= 0) return r > 0;
    if (int r = step_masks(c); r >= 0) return r > 0;
    if (int r = step_results(c); r >= 0) return r > 0;
    if (n == "print_frame_times") {
      const auto& all = studio_.frame_times();
      std::vector<double> ms;
      for (size_t i = std::min(frame_times_from_, all.size()); i < all.size(); ++i) ms.push_back(1000 * all[i]);
      int w = 0, h = 0;
      host_.size(w, h);
      out_ << std::fixed << std::setprecision(1) << "frame times at " << w << "x" << h << ": " << ms.size()
           << " frames, median " << percentile(ms, 50) << " ms, p95 " << percentile(ms, 95) << " ms, max "
           << (ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())) << " ms ("
           << host_.context().description() << "; load average " << load_average() << ")" << std::endl;
      if (!ms.empty())
        out_ << "drawing CPU per frame: " << 1000 * (drawing_cpu_s() - cpu_from_) / static_cast<double>(ms.size())
             << " ms (UI thread + rasteriser threads)" << std::endl;
      next();
      continue;
    }
    if (n == "reset_frame_times") {
      frame_times_from_ = studio_.frame_times().size();
      cpu_from_ = drawing_cpu_s();
      next();
      continue;
    }
    if (int r = step_checks(c); r >= 0) return r > 0;
    if (int r = step_new_capture(c); r >= 0) return r > 0;
    if (n == "quit") {
      pc_ = cmds_.size();
      return false;
    }
    fail("not implemented");
    return false;
  }
}

// Joint placement (issue 24, item 2): -1 when `c` is none of these, else 1 to draw a frame and
// 0 when the script failed.
int ScriptRunner::step_joints(const ScriptCommand& c) {
  const std::string& n = c.name;
  const auto& ed = studio_.editor();
  if (n == "print_joint") {
    // A bone's name prints its origin (as files name it), a joint's name its handle.
    const int b = ed.empty() ? -1 : ed.current().skeleton.bone_index(c.args[0]);
    const int h = ed.find_handle(c.args[0]);
    if (b < 0 && h < 0) return fail("no joint or bone named '" + c.args[0] + "'"), 0;
    const Eigen::Vector3d J = b >= 0 ? ed.joints()[static_cast<size_t>(b)] : ed.handle_positions()[static_cast<size_t>(h)];
    out_ << std::setprecision(17) << "joint " << c.args[0] << " " << J.x() << " " << J.y() << " " << J.z() << std::endl;
    next();
    return 1;
  }
  if (n == "print_joints") {
    const auto& H = ed.handles();
    const auto P = ed.handle_positions();
    for (size_t i = 0; i < H.size(); ++i)
      out_ << std::setprecision(17) << "joint " << H[i].name << " " << P[i].x() << " " << P[i].y() << " " << P[i].z() << std::endl;
    next();
    return 1;
  }
  if (n == "mirror") {
    if (ed.empty()) return fail("no skeleton to mirror"), 0;
    const size_t before = studio_.messages().size();
    studio_.mirror_skeleton(c.args[0] == "left_to_right");
    for (size_t i = before; i < studio_.messages().size(); ++i) out_ << studio_.messages()[i] << std::endl;
    next();
    return 1;
  }
  if (n == "snap") {
    studio_.set_snap_to_silhouette(c.args[0] == "on");
    next();
    return 1;
  }
  return -1;
}

// Mask painting: -1 when `c` is none of these, else 1 to draw a frame and 0 when the script
// failed. A stroke is made of mouse events on the view, as an operator's would be.
int ScriptRunner::step_masks(const ScriptCommand& c) {
  const std::string& n = c.name;
  if (n == "mask_mode") {
    if (!studio_.set_mask_mode(c.args[0] == "off" ? "" : c.args[0]))
      return fail(studio_.messages().empty() ? "cannot paint masks" : studio_.messages().back()), 0;
    next();
    return 1;
  }
  if (n == "brush") {
    studio_.set_brush(std::stod(c.args[0]), studio_.brush_erases());
    next();
    return 1;
  }
  if (n == "paint" || n == "erase") return stroke(c) ? 1 : 0;
  if (n == "mask_undo" || n == "mask_redo") {
    if (n == "mask_undo" ? !studio_.undo_mask() : !studio_.redo_mask()) return fail("nothing to " + n.substr(5)), 0;
    next();
    return 1;
  }
  if (n == "mask_save") {
    if (!studio_.save_masks()) return fail(studio_.messages().empty() ? "cannot save" : studio_.messages().back()), 0;
    out_ << (studio_.messages().empty() ? "saved" : studio_.messages().back()) << std::endl;
    next();
    return 1;
  }
  if (n == "print_mask") {
    const int cam = studio_.capture() ? studio_.capture()->camera_index(c.args[0]) : -1;
    if (cam < 0) return fail("no camera named '" + c.args[0] + "'"), 0;
    const MaskEditor* e = studio_.find_mask_edit(cam, studio_.frame_index());
    out_ << "mask " << c.args[0] << " frame " << studio_.frame_index() << ": ";
    if (!e) out_ << "not edited";
    else
      out_ << cv::countNonZero(e->mask()) << " px, " << (e->dirty() ? "unsaved" : "saved") << ", undo "
           << (e->can_undo() ? "yes" : "no") << ", redo " << (e->can_redo() ? "yes" : "no");
    out_ << ", brush " << studio_.brush_radius() << " px" << std::endl;
    next();
    return 1;
  }
  return -1;
}

// A brush stroke through image points: move onto the first, press, move through the others one
// per frame, release, move away.
bool ScriptRunner::stroke(const ScriptCommand& c) {
  SyntheticInput& in = host_.input();
  const int cam = studio_.capture() ? studio_.capture()->camera_index(c.args[0]) : -1;
  if (cam < 0 || studio_.mask_camera() != cam) return fail("paint mode is not on in camera '" + c.args[0] + "' (mask_mode first)"), false;
  const int points = static_cast<int>(c.args.size() - 1) / 2;
  const auto point = [&](int i) {
    const Eigen::Vector2d uv(std::stod(c.args[static_cast<size_t>(1 + 2 * i)]), std::stod(c.args[static_cast<size_t>(2 + 2 * i)]));
    return studio_.image_to_screen(c.args[0], uv);
  };
  if (phase_ == 0) studio_.set_brush(studio_.brush_radius(), c.name == "erase");
  if (phase_ <= points) {
    const auto s = point(std::max(0, phase_ - 1));
    if (!s) return fail("camera " + c.args[0] + "'s view is not shown"), false;
    in.mouse_x = static_cast<float>(s->x());
    in.mouse_y = static_cast<float>(s->y());
    in.mouse_down[0] = phase_ >= 1;
  } else if (phase_ == points + 1) {
    in.mouse_down[0] = false;
  } else {
    // What the brush went through: ImGui puts the mouse on whole screen pixels.
    in.mouse_x = in.mouse_y = -1;
    if (const MaskEditor* e = studio_.find_mask_edit(cam, studio_.frame_index())) {
      out_ << "stroke " << c.args[0] << " " << c.name << " radius " << studio_.brush_radius() << " through" << std::setprecision(17);
      for (const auto& p : e->last_stroke()) out_ << " " << p.x() << " " << p.y();
      out_ << std::setprecision(6) << std::endl;
    }
    next();
    return true;
  }
  ++phase_;
  return true;
}

// Keyboard focus, questions and closing: -1 when `c` is none of these, else 1 to draw a frame
// and 0 when the script failed.
int ScriptRunner::step_checks(const ScriptCommand& c) {
  const std::string& n = c.name;
  if (n == "focus_item" || n == "assert_focus") {
    const ImGuiID id = item_id(c.args[0], c.args[1]);
    if (!id) return fail("no window named '" + c.args[0] + "'"), 0;
    if (n == "focus_item") {
      // As after Tab or an arrow key: the keyboard focus is on the item and highlighted.
      ImGui::SetFocusID(id, ImGui::FindWindowByName(c.args[0].c_str()));
      ImGui::FocusWindow(ImGui::FindWindowByName(c.args[0].c_str()));
      GImGui->NavDisableHighlight = false;
      GImGui->NavDisableMouseHover = true;
    } else if (ImGui::GetFocusID() != id) {
      return fail("the keyboard focus is not on '" + c.args[1] + "' in " + c.args[0]), 0;
    }
    next();
    return 1;
  }
  if (n == "assert_source") {
    const std::string got = studio_.editor().empty() ? "none" : studio_.editor().current().source;
    if (got != c.args[0]) return fail("the skeleton's source is " + got + ", expected " + c.args[0]), 0;
    next();
    return 1;
  }
  if (n == "assert_frame") {
    if (studio_.frame_index() != static_cast<int>(std::stod(c.args[0])))
      return fail("frame is " + std::to_string(studio_.frame_index()) + ", expected " + c.args[0]), 0;
    next();
    return 1;
  }
  if (n == "assert_playing") {
    if (studio_.playing() != (c.args[0] == "true")) return fail(std::string("playing is ") + (studio_.playing() ? "true" : "false")), 0;
    next();
    return 1;
  }
  if (n == "confirm") {
    if (!studio_.question()) return fail("nothing is asked"), 0;
    out_ << "asked: " << *studio_.question() << " -> " << c.args[0] << std::endl;
    studio_.answer(c.args[0] == "yes");
    next();
    return 1;
  }
  if (n == "assert_no_question") {
    if (studio_.question()) return fail("the studio asks: " + *studio_.question()), 0;
    next();
    return 1;
  }
  if (n == "reset_skeleton" || n == "ask_cancel_job" || n == "close_window") {
    if (n == "reset_skeleton") studio_.request_reset_skeleton();
    else if (n == "ask_cancel_job") studio_.request_cancel_job();
    else host_.request_close();  // as the window's close button
    next();
    return 1;
  }
  if (n == "export_option" || n == "export") {
    if (n == "export_option" ? !studio_.set_export_option(c.args[0], c.args[1]) : !studio_.request_export())
      return fail(studio_.messages().empty() ? "cannot export" : studio_.messages().back()), 0;
    next();
    return 1;
  }
  if (n == "wait_file") {
    if (!studio_.project()) return fail("nothing is open"), 0;
    if (std::filesystem::exists(studio_.project()->path(c.args[0]))) {
      next();
      return 1;
    }
    const double elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - phase_start_).count();
    if (elapsed_ms > std::stod(c.args[1])) return fail(c.args[0] + " did not appear in the project"), 0;
    return 1;
  }
  if (n == "wait_closed") {
    if (!host_.open()) {
      pc_ = cmds_.size();
      return 0;
    }
    const double elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - phase_start_).count();
    if (elapsed_ms > std::stod(c.args[0])) return fail("the studio is still open"), 0;
    return 1;
  }
  return -1;
}

void ScriptRunner::after_frame() {
  if (!want_capture_) return;
  want_capture_ = false;
  try {
    save_png(capture_path_, capture_);
    out_ << "screenshot " << capture_path_ << " (" << capture_.cols << "x" << capture_.rows << ")" << std::endl;
  } catch (const std::exception& e) {
    error_ = std::string("screenshot failed: ") + e.what();
    out_ << error_ << std::endl;
  }
}

}  // namespace tt::ui
