#include "ui/studio.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include <glad/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <opencv2/imgcodecs.hpp>
#include <tt_shaders/shaders.hpp>

#include "core/body/placement_check.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/pipeline/calibration_fit.hpp"
#include "core/render/shader_program.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::ui {

namespace fs = std::filesystem;

const std::array<float, 3> kColorBoth{0.25f, 0.85f, 0.35f};     // input and model agree
const std::array<float, 3> kColorMissing{0.95f, 0.25f, 0.20f};  // input only: missing geometry
const std::array<float, 3> kColorExcess{0.25f, 0.55f, 1.00f};   // model only: excess geometry
const std::array<float, 3> kColorMaskOnly{0.95f, 0.80f, 0.20f}; // input mask while no model exists

Studio::Studio(Host& host) : host_(host) {
  const char* prof = std::getenv("TT_STUDIO_PROFILE");
  profile_ = prof && *prof && std::string(prof) != "0";
  host_.context().make_current();
  renderer_ = std::make_unique<render::CameraRenderer>();
  overlay_program_ = render::compile_program(shaders::ui_overlay_vs, shaders::ui_overlay_fs, "ui_overlay");
  glGenVertexArrays(1, &empty_vao_);
  jobs_.set_wake([&host] { host.wake(); });
  new_capture_.set_wake([&host] { host.wake(); });
  host_.set_reserved_keys({GLFW_KEY_LEFT, GLFW_KEY_RIGHT, GLFW_KEY_HOME, GLFW_KEY_END, GLFW_KEY_SPACE});
  std::snprintf(export_path_, sizeof export_path_, "%s", "");
}

Studio::~Studio() {
  jobs_.cancel();
  jobs_.wait_for(std::chrono::seconds(5));
  host_.context().make_current();
  views_.clear();
  display_mesh_.reset();
  model_texture_.reset();
  viewport_fb_.reset();
  renderer_.reset();
  if (overlay_program_) glDeleteProgram(overlay_program_);
  if (empty_vao_) glDeleteVertexArrays(1, &empty_vao_);
}

void Studio::message(const std::string& m) {
  messages_.push_back(m);
  if (messages_.size() > 50) messages_.erase(messages_.begin());
  std::fprintf(stderr, "studio: %s\n", m.c_str());
}

int Studio::frame_count() const { return cap_ ? static_cast<int>(cap_->frames.size()) : 0; }

void Studio::set_frame(int t) {
  const int n = frame_count();
  frame_ = n > 0 ? std::clamp(t, 0, n - 1) : 0;
}

bool Studio::select_joint(const std::string& name) {
  const int h = editor_.find_handle(name);
  if (h < 0) return false;
  selected_joint_ = editor_.handles()[static_cast<size_t>(h)].name;
  selected_bone_ = editor_.handles()[static_cast<size_t>(h)].bone;
  return true;
}

int Studio::selected_handle() const { return selected_joint_.empty() ? -1 : editor_.find_handle(selected_joint_); }

void Studio::mirror_skeleton(bool left_to_right) {
  const auto out = editor_.mirror(left_to_right);
  ++committed_edits_;
  if (out.problems.empty()) message(std::string("mirrored ") + (left_to_right ? "left onto right" : "right onto left") + " exactly");
  for (const auto& n : out.problems) message("mirror: not exact: " + n);
  for (const auto& n : out.notes) message("mirror: " + n);
}

bool Studio::views_ready() const {
  if (!cap_ || views_.empty()) return false;
  for (const auto& v : views_)
    if (!v.shown) return false;
  return true;
}

std::optional<Eigen::Vector2d> Studio::joint_on_screen(const std::string& view, int handle) const {
  auto it = screen_joints_.find(view);
  if (it == screen_joints_.end() || handle < 0 || handle >= static_cast<int>(it->second.pos.size())) return std::nullopt;
  if (!it->second.visible[static_cast<size_t>(handle)]) return std::nullopt;
  return it->second.pos[static_cast<size_t>(handle)];
}

// ---------------------------------------------------------------- opening
namespace {

std::shared_ptr<const DisplayModel> load_display_model(const pipeline::Project& p) {
  auto m = std::make_shared<DisplayModel>();
  if (auto f = pipeline::load_final_model(p)) {
    m->skinned = std::make_shared<const body::SkinnedModel>(std::move(f->model));
    m->poses = std::move(f->poses);
    m->source = "final";
    m->dir = p.path("final");
  } else {
    for (int k = 99; k >= 0 && !m->skinned; --k) {
      const fs::path d = p.iteration_dir(k);
      if (!fs::exists(d / "rest.ply") || !fs::exists(d / "weights.json")) continue;
      m->skinned = std::make_shared<const body::SkinnedModel>(pipeline::load_skinned_model(d));
      if (fs::exists(d / "poses.json")) m->poses = pipeline::load_poses(d / "poses.json", m->skinned->skeleton);
      m->source = d.filename().string();
      m->dir = d;
    }
  }
  if (!m->skinned) {
    if (!fs::exists(p.path("initial_hull.ply"))) return nullptr;
    m->rigid = geometry::read_ply(p.path("initial_hull.ply"));
    m->source = "initial_hull";
  }
  // The final model with the export's atlas (seam vertices split, one UV each) and texture.
  if (m->skinned && m->source == "final") {
    try {
      if (auto t = pipeline::load_textured_model(p.path("final"), *m->skinned)) {
        m->skinned = std::make_shared<const body::SkinnedModel>(std::move(t->model));
        m->texture = std::move(t->texture);
      }
    } catch (const std::exception&) {
      // An unreadable atlas leaves the untextured model.
    }
  }
  return m;
}

}  // namespace

// The automatic guess started at open gives way to whatever the operator starts or opens next.
bool Studio::stop_auto_guess() {
  if (!auto_guess_ || !jobs_.running() || jobs_.status().name != "fit") return !jobs_.running();
  jobs_.cancel();
  if (!jobs_.wait_for(std::chrono::seconds(10))) return false;
  take_snapshots();
  message("the automatic guess was stopped");
  return true;
}

bool Studio::open(const fs::path& path_in) {
  if (jobs_.running() && !stop_auto_guess()) {
    message("cannot open while a job runs: cancel it first");
    return false;
  }
  if (unsaved_masks() > 0) {
    confirm_discard_masks("Open " + path_in.string(), [this, path_in] { open(path_in); });
    message("not opened: edited masks are not saved");
    return false;
  }
  fs::path created;  // a project folder this call made: removed again when the open fails
  try {
    const fs::path path = fs::absolute(path_in);
    std::optional<pipeline::Project> proj;
    std::shared_ptr<const capture::Capture> cap;
    const FolderKind kind = folder_kind(path);
    if (kind == FolderKind::kProject) {
      proj = pipeline::open_project(path);
    } else if (kind == FolderKind::kCapture) {
      cap = std::make_shared<const capture::Capture>(capture::read_capture(path));  // before making its project
      const fs::path pd = pipeline::default_project_dir(path);
      if (!pipeline::is_project_dir(pd) && !fs::exists(pd)) created = pd;
      proj = pipeline::is_project_dir(pd) ? pipeline::open_project(pd)
                                          : pipeline::create_project(pd, path, pipeline::ProjectSettings{});
    } else {
      input_error(path.string() + ": neither a capture (capture.json) nor a project (project.json)");
    }
    // The cameras as the project's last reconstruction refined them, so overlays line up.
    cap = std::make_shared<const capture::Capture>(pipeline::project_capture(*proj));
    pipeline::PlacedSkeleton placed;
    const fs::path skel_file = proj->path("skeleton.json");
    std::optional<pipeline::PlacedSkeleton> auto_fit;
    if (fs::exists(skel_file)) {
      placed = pipeline::load_placed_skeleton(skel_file);
      if (placed.source == "auto") auto_fit = placed;
    } else {
      placed.skeleton = body::default_skeleton();
      placed.pose = placed.skeleton.zero_pose();
      placed.source = "auto";
    }
    auto model = load_display_model(*proj);
    nlohmann::json report;
    if (fs::exists(proj->path("report.json"))) report = read_json(proj->path("report.json"));
    std::shared_ptr<const geometry::Mesh> gt;
    if (fs::exists(cap->root / "ground_truth" / "mesh_0000.ply"))
      gt = std::make_shared<const geometry::Mesh>(geometry::read_ply(cap->root / "ground_truth" / "mesh_0000.ply"));

    // Everything loaded: swap it in, and every panel starts afresh.
    cap_ = cap;
    project_ = proj;
    model_ = model;
    report_ = report;
    ground_truth_ = gt;
    editor_.open(std::move(placed), skel_file);
    auto_fit_ = auto_fit;
    reset_panels();
    cache_.set_capture(cap_);
    mask_ = MaskPaint{};
    views_.clear();
    for (size_t c = 0; c < cap_->cameras.size(); ++c) {
      ImageViewState v;
      v.camera = static_cast<int>(c);
      views_.push_back(std::move(v));
    }
    display_mesh_.reset();
    display_mesh_key_.clear();
    posed_key_.clear();
    gt_distance_.clear();
    gt_distance_key_.clear();
    viewport_key_.clear();
    screen_joints_.clear();
    frame_ = 0;
    playing_ = false;
    // The orbit camera looks at the table centre from about the cameras' distance.
    const Eigen::Matrix4d W0 = cap_->frames.empty() ? Eigen::Matrix4d::Identity() : cap_->frames[0].table_to_world;
    // The orbit camera looks at the subject from the side of the reconstruct cameras, far enough
    // to show their frusta.
    orbit_ = OrbitCamera{};
    orbit_.target = (W0 * Eigen::Vector4d(0, 0, 0.9, 1)).head<3>();
    double far = 2.5;
    Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
    for (const auto& c : cap_->cameras) {
      far = std::max(far, (c.center_world() - orbit_.target).norm());
      if (!c.is_holdout()) mean_dir += (c.center_world() - orbit_.target).normalized();
    }
    if (mean_dir.head<2>().norm() > 1e-6) orbit_.yaw_deg = std::atan2(mean_dir.y(), mean_dir.x()) * 180 / M_PI + 35;
    orbit_.pitch_deg = 28;
    orbit_.distance_m = std::clamp(1.25 * far, 2.5, 15.0);
    recent_.add(path);
    std::snprintf(export_path_, sizeof export_path_, "%s", proj->path("model.glb").c_str());
    message("opened " + proj->root.string() + " (capture " + cap_->root.string() + ")");
    refresh_plan_stale();
    offer_kept_masks();
    // A fresh capture: its initial hull and the automatic skeleton guess start at once.
    if (!fs::exists(skel_file) && start_job("fit")) {
      auto_guess_ = true;
      message("fitting the skeleton to the initial hull (the automatic guess)");
    }
    return true;
  } catch (const std::exception& e) {
    std::error_code ec;
    if (!created.empty()) fs::remove_all(created, ec);
    message(std::string("open failed: ") + e.what());
    return false;
  }
}

// What belonged to the previous project: jobs and their results, staleness, selection, drags,
// questions and the export dialog.
void Studio::reset_panels() {
  jobs_.reset();
  job_out_.reset();
  last_job_state_ = JobState::kIdle;
  poses_seen_ = model_seen_ = skeleton_seen_ = written_seen_ = 0;
  live_poses_.reset();
  step_skeleton_version_.clear();
  plan_stale_.clear();
  silhouettes_key_.clear();
  committed_edits_ = 0;
  selected_bone_ = -1;
  selected_joint_.clear();
  medial_axis_key_.clear();
  medial_axis_.release();
  drag_ = Drag{};
  question_.reset();
  closing_ = false;
  show_export_ = false;
  export_request_ = ExportRequest{};
  export_format_ = 0;
  play_accum_ = 0;
  if (gt_pending_.valid()) gt_pending_.wait();
  gt_pending_ = {};
}

void Studio::reload_outputs() {
  if (!project_) return;
  try {
    model_ = load_display_model(*project_);
    report_ = fs::exists(project_->path("report.json")) ? read_json(project_->path("report.json")) : nlohmann::json();
    const fs::path skel_file = project_->path("skeleton.json");
    if (fs::exists(skel_file)) {
      auto s = pipeline::load_placed_skeleton(skel_file);
      if (s.source == "auto") auto_fit_ = s;
      if (s.source != "edited" || editor_.empty()) editor_.open(std::move(s), skel_file);
    }
    live_poses_.reset();
    // A run may have refined the cameras (calibration.json): overlays follow the new model's.
    if (cap_) cap_ = std::make_shared<const capture::Capture>(pipeline::project_capture(*project_));
  } catch (const std::exception& e) {
    message(std::string("reloading the project failed: ") + e.what());
  }
}

// ---------------------------------------------------------------- per frame
namespace {
std::string seconds_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", s);
  return b;
}
}  // namespace

void Studio::take_snapshots() {
  if (job_out_) {
    if (auto p = job_out_->poses.take_if_newer(poses_seen_)) live_poses_ = p;
    if (auto m = job_out_->model.take_if_newer(model_seen_)) {
      auto d = std::make_shared<DisplayModel>();
      d->skinned = m;
      d->source = "job " + jobs_.status().name;
      model_ = d;
      live_poses_.reset();
    }
    if (auto w = job_out_->written.take_if_newer(written_seen_)) message("wrote " + *w);
    if (auto s = job_out_->skeleton.take_if_newer(skeleton_seen_)) {
      if (s->source == "auto") auto_fit_ = *s;
      editor_.replace(*s, s->source);
      ++committed_edits_;
    }
  }
  const JobStatus st = jobs_.status();
  if (st.state != last_job_state_) {
    if (last_job_state_ == JobState::kRunning) {
      if (st.state == JobState::kFailed) message("job " + st.name + " failed: " + st.error);
      else message("job " + st.name + " " + job_state_name(st.state) + " after " + seconds_text(st.elapsed_s));
      if (st.state == JobState::kDone) {
        step_skeleton_version_[st.name] = committed_edits_;
      }
      if (job_out_ && job_out_->project_changed) {
        reload_outputs();
        refresh_plan_stale();
      }
    }
    last_job_state_ = st.state;
  }
}

// Before the loop runs with a hand placement: when it puts clearly more of the skeleton outside
// the reconstruct views' silhouettes at frame 0 than the automatic fit did, ask first.
bool Studio::ask_about_placement() {
  constexpr double kWorseBy = 0.05;  // share of bone points: a limb or two off the body
  if (placement_confirmed_ || !auto_fit_ || editor_.empty() || editor_.current().source != "edited") return false;
  std::vector<cv::Mat> masks(cap_->cameras.size());
  for (int c : cap_->reconstruct_cameras())
    if (cap_->has_masks(c)) masks[static_cast<size_t>(c)] = cap_->load_mask(c, 0);
  const auto& placed = editor_.current();
  const double mine = body::share_outside_silhouettes(placed.skeleton, placed.pose, *cap_, masks, 0);
  const double fit = body::share_outside_silhouettes(auto_fit_->skeleton, auto_fit_->pose, *cap_, masks, 0);
  if (!(mine > fit + kWorseBy)) return false;
  char q[320];
  std::snprintf(q, sizeof q,
                "Your placement puts %.0f%% of the skeleton outside the silhouettes of the reconstruct views at frame 0 "
                "(the automatic fit: %.0f%%). Run the loop with your placement anyway?",
                100 * mine, 100 * fit);
  ask(q, "Run with my placement", [this] {
    placement_confirmed_ = true;
    start_job("loop");
    placement_confirmed_ = false;
  });
  return true;
}

bool Studio::start_job(const std::string& name) {
  const StepDef* step = find_step(name);
  if (!step) {
    message("unknown step '" + name + "'");
    return false;
  }
  if (!step->missing.empty() || !step->run) {
    message("cannot run " + name + ": " + step->missing);
    return false;
  }
  if (!cap_ || !project_) {
    message("cannot run " + name + ": nothing is open");
    return false;
  }
  if (name == "loop" && ask_about_placement()) {
    message("asked first: the placement sits worse in the silhouettes than the automatic fit");
    return true;
  }
  if (jobs_.running()) stop_auto_guess();
  take_snapshots();  // a job that ended since the last frame is taken in (outputs, staleness) first
  auto_guess_ = false;
  if (unsaved_masks() > 0)
    message(std::to_string(unsaved_masks()) + " edited mask(s) are not saved: " + name + " reads the masks on disk");
  JobInputs in;
  in.capture = cap_;
  in.project = *project_;
  in.skeleton = editor_.snapshot();
  if (model_) {
    in.model = model_->skinned;
    in.poses = live_poses_ ? *live_poses_ : model_->poses;
    in.model_dir = model_->dir;
    if (!model_->skinned) in.rigid = model_->rigid;
  }
  in.texture_size = export_texture_size_;
  in.export_request = export_request_;
  auto out = std::make_shared<JobOutputs>();
  auto run = step->run;
  const bool ok = jobs_.start(name, [run, in, out](const JobContext& ctx) { run(ctx, in, *out); }, job_progress(name));
  if (!ok) {
    message("a job is already running");
    return false;
  }
  job_out_ = out;
  poses_seen_ = model_seen_ = skeleton_seen_ = written_seen_ = 0;
  last_job_state_ = JobState::kRunning;
  return true;
}

Eigen::VectorXd Studio::model_pose(int t) const {
  if (!model_ || !model_->skinned) return {};
  const body::Skeleton& s = model_->skinned->skeleton;
  const auto good = [&](const Eigen::VectorXd& p) { return p.size() == s.dof_count(); };
  if (live_poses_ && t < static_cast<int>(live_poses_->size()) && good((*live_poses_)[static_cast<size_t>(t)]))
    return (*live_poses_)[static_cast<size_t>(t)];
  if (t < static_cast<int>(model_->poses.size()) && good(model_->poses[static_cast<size_t>(t)]))
    return model_->poses[static_cast<size_t>(t)];
  if (!editor_.empty() && good(editor_.current().pose)) return editor_.current().pose;
  return s.zero_pose();
}

Eigen::Matrix4d Studio::world_from_table(int t) const {
  if (!cap_ || t < 0 || t >= frame_count()) return Eigen::Matrix4d::Identity();
  return cap_->frames[static_cast<size_t>(t)].table_to_world;
}

void Studio::update_posed_mesh() {
  if (!model_) {
    display_mesh_.reset();
    posed_vertices_.clear();
    return;
  }
  rebuild_display_mesh();
  if (!display_mesh_ || !model_->skinned) return;
  const Eigen::VectorXd theta = model_pose(frame_);
  std::string key = std::to_string(reinterpret_cast<uintptr_t>(model_.get())) + "/" + display_mesh_key_ + "/";
  for (int i = 0; i < theta.size(); ++i) key += std::to_string(theta[i]) + ",";
  if (key == posed_key_) return;
  posed_key_ = key;
  const geometry::Mesh posed = body::pose_mesh(*model_->skinned, theta);
  display_mesh_->update_positions(posed.vertices, &posed.normals);
  posed_vertices_ = posed.vertices;
  ++posed_version_;
}

// The frame keys and Space reach the studio only (the host keeps them from ImGui's navigation).
void Studio::handle_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || browser_.visible() || question_) return;
  const int n = frame_count();
  if (n == 0) return;
  if (host_.reserved_pressed(GLFW_KEY_RIGHT, true)) set_frame(frame_ + 1 >= n && loop_ ? 0 : frame_ + 1);
  if (host_.reserved_pressed(GLFW_KEY_LEFT, true)) set_frame(frame_ - 1 < 0 && loop_ ? n - 1 : frame_ - 1);
  if (host_.reserved_pressed(GLFW_KEY_HOME, false)) set_frame(0);
  if (host_.reserved_pressed(GLFW_KEY_END, false)) set_frame(n - 1);
  if (host_.reserved_pressed(GLFW_KEY_SPACE, false)) playing_ = !playing_;
  if (mask_.camera >= 0) {
    mask_shortcuts();  // undo and redo act on the mask being painted
  } else {
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
      if (io.KeyShift) editor_.redo();
      else editor_.undo();
    }
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) editor_.redo();
  }
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) browser_.open(project_ ? project_->root.parent_path() : fs::current_path());
}

bool Studio::frame(cv::Mat* capture_out) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  host_.context().make_current();
  host_.begin_frame();
  take_snapshots();
  handle_close_request();
  for (const auto& p : host_.take_dropped_paths()) open(p);
  const auto t_begin = Clock::now();
  cache_.pump(4);
  const auto t_pump = Clock::now();
  const ImGuiIO& io = ImGui::GetIO();
  if (playing_ && frame_count() > 1) {
    play_accum_ += io.DeltaTime;
    const double step = 1.0 / std::max(1.f, play_fps_);
    if (play_accum_ >= step) {
      play_accum_ = std::fmod(play_accum_, step);
      if (frame_ + 1 < frame_count()) set_frame(frame_ + 1);
      else if (loop_) set_frame(0);
      else playing_ = false;
    }
  }
  handle_shortcuts();
  if (cap_) {
    for (int dt = -2; dt <= 4; ++dt) {
      const int t = frame_ + dt;
      if (t < 0 || t >= frame_count() || dt == 0) continue;
      for (size_t c = 0; c < cap_->cameras.size(); ++c) {
        cache_.prefetch(static_cast<int>(c), t, ImageKind::kImage);
        if (cap_->has_masks(static_cast<int>(c))) cache_.prefetch(static_cast<int>(c), t, ImageKind::kMask);
      }
    }
  }
  try {
    update_posed_mesh();
  } catch (const std::exception& e) {
    message(std::string("posing the model failed: ") + e.what());
    model_.reset();
  }
  const auto t_pose = Clock::now();
  draw_menu();
  draw_layout();
  if (auto chosen = browser_.draw(recent_)) open(*chosen);
  if (auto made = new_capture_.draw()) open(*made);
  draw_export_dialog();
  draw_question();
  const auto t_draw = Clock::now();
  host_.end_frame(capture_out);
  host_.set_idle_wait(idle_wait_s());
  const auto t_end = Clock::now();
  frame_times_.push_back(std::chrono::duration<double>(t_end - t0).count() - host_.last_wait_s());
  if (profile_) {
    const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    profile_sums_[0] += ms(t0, t_begin) - 1000 * host_.last_wait_s();
    profile_sums_[1] += ms(t_begin, t_pump);
    profile_sums_[2] += ms(t_pump, t_pose);
    profile_sums_[3] += ms(t_pose, t_draw);
    profile_sums_[4] += ms(t_draw, t_end);
    const double total = ms(t0, t_end) - 1000 * host_.last_wait_s();
    if (total > 40)
      std::fprintf(stderr, "studio slow frame %zu: %.1f ms: begin %.1f upload %.1f pose %.1f views %.1f render %.1f\n",
                   frame_times_.size(), total, ms(t0, t_begin) - 1000 * host_.last_wait_s(), ms(t_begin, t_pump),
                   ms(t_pump, t_pose), ms(t_pose, t_draw), ms(t_draw, t_end));
    if (++profile_frames_ % 30 == 0) {
      std::fprintf(stderr, "studio profile (ms/frame over 30): begin %.1f upload %.1f pose %.1f views %.1f render %.1f\n",
                   profile_sums_[0] / 30, profile_sums_[1] / 30, profile_sums_[2] / 30, profile_sums_[3] / 30,
                   profile_sums_[4] / 30);
      profile_sums_.fill(0);
    }
  }
  return host_.open();
}

// How long the window may sleep before the next frame: it draws at once while something moves
// (a drag, a held button, images decoding, a distance shading being computed), at the next
// playback step while playing, a few times a second while a job runs (its progress also wakes
// it) and rarely when idle.
double Studio::idle_wait_s() const {
  if (drag_.handle >= 0 || ImGui::IsAnyMouseDown() || !cache_.idle() || gt_pending_.valid()) return 0;
  if (playing_ && frame_count() > 1) return std::max(0.0, 1.0 / std::max(1.f, play_fps_) - play_accum_);
  if (jobs_.running() || closing_ || new_capture_.busy()) return 0.5;
  if (ImGui::GetIO().WantTextInput) return 0.5;  // the text cursor blinks
  return 2.0;
}

// ---------------------------------------------------------------- questions
void Studio::ask(const std::string& q, const std::string& yes_label, std::function<void()> yes, std::function<void()> no) {
  question_ = Question{q, yes_label, std::move(yes), std::move(no)};
}

bool Studio::answer(bool yes) {
  if (!question_) return false;
  Question q = std::move(*question_);
  question_.reset();
  message((yes ? "confirmed: " : "declined: ") + q.text);
  if (yes && q.yes) q.yes();
  if (!yes && q.no) q.no();
  return true;
}

void Studio::draw_question() {
  const char* id = "Please confirm";
  if (!question_ && !question_shown_) return;
  if (question_) ImGui::OpenPopup(id);
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(ds.x * 0.5f, ds.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  question_shown_ = ImGui::BeginPopupModal(id, nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
  if (!question_shown_) return;
  if (question_) {
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 32);
    ImGui::TextUnformatted(question_->text.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::Button(question_->yes_label.c_str())) answer(true);
    ImGui::SameLine();
    if (question_ && (ImGui::Button("No") || ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false))) answer(false);
  }
  // Answered (by a button, or by a script between frames): the modal closes.
  if (!question_) {
    ImGui::CloseCurrentPopup();
    question_shown_ = false;
  }
  ImGui::EndPopup();
}

void Studio::request_reset_skeleton() {
  if (editor_.empty()) return;
  ask("Reset the skeleton to the one the project held when it was opened? (Undo brings the edits back.)", "Reset",
      [this] {
        editor_.reset();
        ++committed_edits_;
      });
}

void Studio::request_cancel_job() {
  if (!jobs_.running()) return;
  ask("Cancel the running job '" + jobs_.status().name + "'? The step it is in is lost; finished steps are kept.",
      "Cancel the job", [this] { jobs_.cancel(); });
}

// Closing the window while a job runs asks first; on yes the job is cancelled and the window
// closes once it has stopped (its finished steps are saved in the project).
void Studio::terminate() {
  if (closing_) return;
  closing_ = true;
  keep_unsaved_masks();
  if (jobs_.running()) jobs_.cancel();
}

void Studio::handle_close_request() {
  if (closing_ && !jobs_.running()) {
    host_.request_close();
    return;
  }
  if (!host_.open() && !jobs_.running() && unsaved_masks() > 0) {
    host_.keep_open();
    if (!question_) confirm_discard_masks("Close the studio", [this] { host_.request_close(); });
    return;
  }
  if (host_.open() || !jobs_.running()) return;
  host_.keep_open();
  if (closing_ || question_) return;
  ask("A job ('" + jobs_.status().name + "') is running. Cancel it and close the studio? Finished steps are kept.",
      "Cancel the job and close", [this] {
        closing_ = true;
        jobs_.cancel();
      });
}

// ---------------------------------------------------------------- menu and layout
void Studio::draw_menu() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New capture...", nullptr, false, !new_capture_.busy())) new_capture_.open();
    if (ImGui::MenuItem("Open...", "Ctrl+O")) browser_.open(project_ ? project_->root.parent_path() : fs::current_path());
    if (ImGui::BeginMenu("Open recent", !recent_.entries().empty())) {
      for (const auto& r : recent_.entries())
        if (ImGui::MenuItem(r.c_str())) open(r);
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Export...", nullptr, false, model_ != nullptr)) show_export_ = true;
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) host_.request_close();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, editor_.can_undo())) editor_.undo();
    if (ImGui::MenuItem("Redo", "Ctrl+Y", false, editor_.can_redo())) editor_.redo();
    ImGui::Separator();
    if (ImGui::BeginMenu("Paint mask", cap_ != nullptr)) {
      for (const auto& c : cap_->cameras)
        if (ImGui::MenuItem(("camera " + c.name).c_str(), nullptr, mask_.camera == cap_->camera_index(c.name))) set_mask_mode(c.name);
      if (ImGui::MenuItem("off", nullptr, mask_.camera < 0)) set_mask_mode("");
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Save masks", nullptr, false, unsaved_masks() > 0)) save_masks();
    ImGui::EndMenu();
  }
  if (project_) {
    ImGui::TextDisabled("  %s", project_->root.c_str());
  } else {
    ImGui::TextDisabled("  nothing open: File > Open, or drop a capture folder here");
  }
  if (!messages_.empty()) {
    const std::string& m = messages_.back();
    const float w = ImGui::CalcTextSize(m.c_str()).x;
    ImGui::SameLine(std::max(ImGui::GetCursorPosX() + 20, ImGui::GetWindowWidth() - w - 12));
    const bool bad = m.find("fail") != std::string::npos || m.find("cannot") != std::string::npos ||
                     m.find("error") != std::string::npos;
    ImGui::TextColored(bad ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.7f, 0.8f, 0.7f, 1), "%s", m.c_str());
  }
  ImGui::EndMainMenuBar();
}

void Studio::draw_layout() {
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  const float menu_h = ImGui::GetFrameHeight();
  const float scrub_h = 64;
  const float right_w = std::clamp(ds.x * 0.30f, 300.f, 470.f);
  const float left_w = ds.x - right_w;
  const float body_h = ds.y - menu_h - scrub_h;
  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus;
  const auto place = [](float x, float y, float w, float h) {
    ImGui::SetNextWindowPos(ImVec2(x, y), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(w, h), ImGuiCond_Always);
  };
  // Image views: one per camera across the top of the left area.
  const float views_h = std::floor(body_h * 0.5f);
  if (views_.empty()) {
    place(0, menu_h, left_w, views_h);
    ImGui::Begin("Cameras", nullptr, fixed);
    ImGui::TextDisabled("No capture open. File > Open (Ctrl+O), drop a folder onto the window,\n"
                        "or start with `turntable studio CAPTURE`.");
    ImGui::End();
  } else {
    const float vw = std::floor(left_w / static_cast<float>(views_.size()));
    for (size_t i = 0; i < views_.size(); ++i) {
      auto& v = views_[i];
      const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
      place(vw * static_cast<float>(i), menu_h, i + 1 == views_.size() ? left_w - vw * static_cast<float>(i) : vw, views_h);
      const std::string title = "Camera " + cam.name + (cam.is_holdout() ? "  (holdout)" : "") + "###cam" + std::to_string(i);
      if (cam.is_holdout()) ImGui::PushStyleColor(ImGuiCol_TitleBg, ImVec4(0.45f, 0.28f, 0.05f, 1));
      if (cam.is_holdout()) ImGui::PushStyleColor(ImGuiCol_TitleBgActive, ImVec4(0.6f, 0.36f, 0.06f, 1));
      ImGui::Begin(title.c_str(), nullptr, fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
      if (cam.is_holdout()) ImGui::PopStyleColor(2);
      if (mask_.camera == v.camera) draw_mask_toolbar();
      const ImVec2 avail = ImGui::GetContentRegionAvail();
      draw_image_view(v, avail.x, avail.y);
      ImGui::End();
    }
  }
  place(0, menu_h + views_h, left_w, body_h - views_h);
  ImGui::Begin("3D view", nullptr, fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  {
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    draw_viewport(avail.x, avail.y);
  }
  ImGui::End();
  // Right column: skeleton, jobs, plots and summary.
  const float skel_h = std::floor(body_h * 0.37f), jobs_h = std::floor(body_h * 0.28f);
  place(left_w, menu_h, right_w, skel_h);
  ImGui::Begin("Skeleton", nullptr, fixed);
  draw_skeleton_panel();
  ImGui::End();
  place(left_w, menu_h + skel_h, right_w, jobs_h);
  ImGui::Begin("Jobs", nullptr, fixed);
  draw_jobs_panel();
  ImGui::End();
  place(left_w, menu_h + skel_h + jobs_h, right_w, body_h - skel_h - jobs_h);
  ImGui::Begin("Results", nullptr, fixed);
  shown_plot_.reset();
  if (ImGui::BeginTabBar("results")) {
    if (ImGui::BeginTabItem("Plots")) {
      draw_plots_panel();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Summary")) {
      draw_summary_panel();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Log")) {
      for (auto it = messages_.rbegin(); it != messages_.rend(); ++it) ImGui::TextWrapped("%s", it->c_str());
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
  place(0, ds.y - scrub_h, ds.x, scrub_h);
  ImGui::Begin("Frames", nullptr, fixed | ImGuiWindowFlags_NoScrollbar);
  draw_scrubber();
  ImGui::End();
}

}  // namespace tt::ui
