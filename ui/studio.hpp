#pragma once
// The studio (issue 9): one object holding what is open (capture, project, skeleton, model),
// the views (one image view per camera, the 3D viewport), the frame scrubber, the skeleton
// editor, the jobs, plots, summary and export panels. It draws into a Host (a GLFW window or the
// headless EGL framebuffer) one ImGui frame at a time; scripts and tests drive it through the
// same calls the panels make.
#include <array>
#include <functional>
#include <future>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/geometry/mesh.hpp"
#include "core/pipeline/project.hpp"
#include "core/render/renderer.hpp"
#include "ui/file_browser.hpp"
#include "ui/host.hpp"
#include "ui/image_cache.hpp"
#include "ui/job_runner.hpp"
#include "ui/new_capture_wizard.hpp"
#include "ui/plot_widget.hpp"
#include "ui/mask_editor.hpp"
#include "ui/skeleton_editor.hpp"
#include "ui/studio_jobs.hpp"
#include "ui/view_math.hpp"

namespace tt::ui {

/// The model the views show: a skinned model (posed per frame) or, before skinning, a rigid mesh
/// (the initial hull) in the table frame.
struct DisplayModel {
  std::shared_ptr<const body::SkinnedModel> skinned;
  std::vector<Eigen::VectorXd> poses;  // tracked θ_t (may be empty)
  geometry::Mesh rigid;                // when skinned is null
  std::string source;                  // "final", "iter_02", "initial_hull", "job"
  std::filesystem::path dir;           // the folder it was read from (empty for a job's snapshot)
  cv::Mat texture;                     // BGR atlas when the model has one
};

enum class Shading { kShaded = 0, kTextured = 1, kBoneWeights = 2, kDistanceToGt = 3 };

struct OverlayToggles {
  bool both = true, missing = true, excess = true;
  float alpha = 0.45f;
};

/// Colours of the overlay categories (RGB 0..1), shared by the shader and the legend.
extern const std::array<float, 3> kColorBoth, kColorMissing, kColorExcess, kColorMaskOnly;

class Studio {
 public:
  explicit Studio(Host& host);
  ~Studio();
  Studio(const Studio&) = delete;
  Studio& operator=(const Studio&) = delete;

  /// Opens a capture (creating or reopening its project next to it) or a project folder.
  /// Errors are shown in the studio and returned as false; the previous state stays.
  bool open(const std::filesystem::path& path);
  /// One UI frame (poll, draw, present); false once the window was closed.
  bool frame(cv::Mat* capture = nullptr);

  // State the panels change, reachable by scripts and tests.
  bool has_capture() const { return static_cast<bool>(cap_); }
  const capture::Capture* capture() const { return cap_.get(); }
  const std::optional<pipeline::Project>& project() const { return project_; }
  int frame_index() const { return frame_; }
  int frame_count() const;
  void set_frame(int t);
  void set_playing(bool p) { playing_ = p; }
  bool playing() const { return playing_; }
  /// Selects a joint handle by joint name ("wrist_l") or bone name (the handle at its origin).
  bool select_joint(const std::string& name);
  /// The selected handle (index into editor().handles(), -1 when none) and its bone.
  int selected_handle() const;
  int selected_bone() const { return selected_bone_; }
  SkeletonEditor& editor() { return editor_; }
  JobRunner& jobs() { return jobs_; }
  /// Changes one of the project's settings (pipeline/settings.hpp) from text, saves project.json
  /// and marks the steps that read it, and those downstream, stale; false (with a message) for an
  /// unknown setting or an invalid value.
  bool set_setting(const std::string& name, const std::string& value);
  /// Steps a run of the loop would redo (the dry run of pipeline::plan_reconstruct against
  /// steps.json: a setting they read, an input or the skeleton changed since they ran, or they
  /// never ran) and steps that ran before the skeleton was last edited in this session.
  std::set<std::string> stale_steps() const;
  /// Starts a step of studio_steps(); false with an error shown when it cannot start.
  bool start_job(const std::string& name);
  const std::vector<std::string>& messages() const { return messages_; }
  void set_shading(Shading s) { shading_ = s; }
  /// The Plots page's series: "energy", "E_sil" or "Jaccard" (false for another name).
  bool set_plot(const std::string& name);
  /// What the Plots page drew in the last frame (nullopt when it was not shown).
  struct ShownPlot {
    std::string name;
    std::vector<float> values;
    PlotDrawn drawn;
    double x0 = 0, dx = 1;
  };
  const std::optional<ShownPlot>& shown_plot() const { return shown_plot_; }
  /// The 3D view's colour bar in the last frame: "TITLE [LO..HI UNIT]", empty when none is shown.
  const std::string& shown_legend() const { return shown_legend_; }
  void set_move_mode(MoveMode m) { move_mode_ = m; }
  /// Snap-to-silhouette: a drag released in a camera view puts the joint on the nearest point of
  /// the medial axis of that view's input silhouette (then IK, as during the drag).
  void set_snap_to_silhouette(bool on) { snap_to_silhouette_ = on; }
  bool snap_to_silhouette() const { return snap_to_silhouette_; }
  /// The skeleton panel's Mirror buttons (messages say what could not be mirrored exactly).
  void mirror_skeleton(bool left_to_right);

  /// A question before a destructive action (reset, overwrite, cancel, close while a job runs),
  /// shown as a modal; `yes` runs on the confirming button, `no` (may be empty) otherwise.
  void ask(const std::string& question, const std::string& yes_label, std::function<void()> yes,
           std::function<void()> no = {});
  /// The pending question's text, or nullptr.
  const std::string* question() const { return question_ ? &question_->text : nullptr; }
  /// Answers the pending question as its buttons do; false when nothing is asked.
  bool answer(bool yes);
  /// The skeleton panel's Reset and the Jobs panel's Cancel: both ask first.
  void request_reset_skeleton();
  void request_cancel_job();

  /// The export dialog's fields, by name: path, format (glb|obj|ply), animation and texture
  /// (true|false), texture_size; false (with a message) for a bad name or value.
  bool set_export_option(const std::string& name, const std::string& value);
  /// The dialog's Export button: the typed path in the chosen format (a path without a known
  /// extension gets the format's); asks before overwriting a file, then starts the export job.
  bool request_export();

  /// Screen position (pixels, top-left origin) of a joint handle in a camera's image view or in
  /// the 3D viewport (camera "3d"), as drawn in the last frame; nullopt when not visible.
  std::optional<Eigen::Vector2d> joint_on_screen(const std::string& view, int handle) const;
  /// Seconds each frame took, from begin to presented (without the window's wait for events).
  const std::vector<double>& frame_times() const { return frame_times_; }
  /// True when the image views of the current frame are decoded and shown.
  bool views_ready() const;

  /// File > New capture: the wizard that makes a capture from a rig's streams and calibrations.
  NewCaptureWizard& new_capture() { return new_capture_; }

  /// Closes without asking: a running job is cancelled first and the studio closes once it has
  /// stopped (the signal path; the window's close button asks).
  void terminate();

  // Mask painting (studio_masks.cpp, issue 23 item 6): in one camera's view, left drag paints
  // (or erases) the shown frame's silhouette with a round brush; edits stay pending per camera
  // and frame until saved to masks/ and are shown at once as the view's input silhouette.
  /// Paint mode in the named camera's view (false with a message for an unknown camera), or off
  /// (empty name). Edits are kept when it is turned off.
  bool set_mask_mode(const std::string& camera);
  /// The camera painted in, -1 when paint mode is off.
  int mask_camera() const { return mask_.camera; }
  void set_brush(double radius_px, bool erase);
  double brush_radius() const { return mask_.radius_px; }
  bool brush_erases() const { return mask_.erase; }
  /// The edit of camera c's mask at the current frame, started from its mask (or segmentation)
  /// when missing; nullptr with a message when it cannot be read.
  MaskEditor* mask_edit(int c);
  /// The pending edit of camera c at frame t, if any.
  const MaskEditor* find_mask_edit(int c, int t) const;
  bool undo_mask();
  bool redo_mask();
  /// Writes every edited mask to masks/<camera>/<frame>.png atomically; a camera without masks
  /// gets the segmentation of its other frames first. Marks the silhouettes stale.
  bool save_masks();
  /// Edited masks not saved yet.
  int unsaved_masks() const;
  /// When the studio is stopped by a signal (SIGTERM at logout, Ctrl-C), unsaved mask edits go
  /// to <project>/recovery/masks/<camera>/<frame>.png; the next open of the project offers them
  /// back (unsaved, one undo from the file's mask) or discards them. Returns how many were kept.
  int keep_unsaved_masks();
  /// Screen position of image pixel uv in a camera's view, as drawn in the last frame.
  std::optional<Eigen::Vector2d> image_to_screen(const std::string& camera, const Eigen::Vector2d& uv) const;

 private:
  friend struct StudioPanels;
  struct ImageViewState {
    int camera = 0;
    double zoom = 1.0;
    Eigen::Vector2d center = Eigen::Vector2d(-1, -1);  // image pixel at the view's centre
    OverlayToggles overlay;
    std::unique_ptr<render::Framebuffer> composite_fb;
    cv::Mat model_mask;          // the model's silhouette shown (CPU rasteriser), 0/255
    GlTexture model_texture;     // the same, for the overlay shader
    std::string composite_key, silhouette_key, xor_key;
    double xor_pct = -1, jaccard = -1;
    bool shown = false;
    Eigen::Vector2d screen_mid = Eigen::Vector2d::Zero();  // the last frame's view transform
    double screen_scale = 0;
    GlTexture edit_texture;    // a pending mask edit of this view's frame, as drawn
    std::string edit_key;
  };
  struct MaskPaint {
    int camera = -1;  // paint mode in this camera's view; -1: off
    bool erase = false;
    double radius_px = 8;
    std::map<std::pair<int, int>, MaskEditor> edits;  // (camera, frame)
  };
  struct ScreenJoints {
    std::vector<Eigen::Vector2d> pos;
    std::vector<bool> visible;
  };

  // studio.cpp
  void take_snapshots();
  void reset_panels();
  void reload_outputs();
  void update_posed_mesh();
  void handle_shortcuts();
  void handle_close_request();
  double idle_wait_s() const;
  void draw_question();
  void draw_menu();
  void draw_layout();
  void message(const std::string& m);
  bool stop_auto_guess();
  bool ask_about_placement();
  Eigen::VectorXd model_pose(int t) const;
  Eigen::Matrix4d world_from_table(int t) const;
  // image_view.cpp
  void draw_image_view(ImageViewState& v, float w, float h);
  // studio_masks.cpp
  /// The input mask the view shows (a pending edit, else the cached file): its texture (0: none),
  /// pixels and a key that changes with them.
  struct ViewMask {
    unsigned texture = 0;
    const cv::Mat* pixels = nullptr;
    std::string key;
  };
  ViewMask view_mask(ImageViewState& v, const ImageCache::Entry* cached);
  void draw_mask_toolbar();
  /// Brush strokes with the left button in a painted view, and the brush's outline.
  void mask_interaction(ImageViewState& v, const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_pixel,
                        double scale, bool hovered);
  void mask_shortcuts();
  /// Asks before `then` when mask edits are unsaved (they would be lost), else runs it.
  void confirm_discard_masks(const std::string& what, std::function<void()> then);
  /// After an open: the question whether to restore the edits keep_unsaved_masks() left.
  void offer_kept_masks();
  void restore_kept_masks(const std::vector<std::pair<int, int>>& kept);  // (camera, frame)
  std::filesystem::path kept_masks_dir() const;
  std::filesystem::path kept_mask_path(int c, int t) const;
  void render_model_silhouette(ImageViewState& v);
  void composite(ImageViewState& v, unsigned image_tex, unsigned mask_tex, const std::string& mask_key, int width, int height);
  // viewport3d.cpp
  void draw_viewport(float w, float h);
  void render_viewport(int w, int h);
  void draw_shading_legend(ImDrawList* dl, ImVec2 top_right);
  void rebuild_display_mesh();
  // panels.cpp
  void draw_scrubber();
  void draw_skeleton_panel();
  void draw_jobs_panel();
  /// The settings read by these stage kinds (every setting when empty), editable.
  void draw_settings_panel(const std::vector<std::string>& kinds = {});
  /// Recomputes plan_stale_ from the project folder (at open, after a settings change, after a job).
  void refresh_plan_stale();
  /// How a step's reports become the whole job's fraction: the stages it runs (plan_run_) on one
  /// bar (LoopProgress); empty for steps that are one stage of their own.
  ProgressMap job_progress(const std::string& step) const;
  void draw_plots_panel();
  void draw_summary_panel();
  void draw_export_dialog();
  void set_export_format(int f);
  bool start_export(const std::filesystem::path& path);
  // joint picking and dragging shared by the views; `mask`: the view's input silhouette (for
  // snap-to-silhouette), null in the 3D view
  void joint_interaction(const std::string& view, const capture::Camera& cam, const Eigen::Matrix4d& camera_from_table,
                         const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_screen,
                         const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_pixel, bool hovered,
                         const cv::Mat* mask = nullptr);
  /// Where a joint dropped at `uv` in a view with this mask snaps to (the nearest medial-axis
  /// pixel within reach_px image pixels), if anywhere.
  std::optional<Eigen::Vector2d> snap_point(const std::string& view, const cv::Mat& mask, const Eigen::Vector2d& uv, double reach_px);

  Host& host_;
  // what is open
  std::shared_ptr<const capture::Capture> cap_;
  std::optional<pipeline::Project> project_;
  std::shared_ptr<const DisplayModel> model_;
  nlohmann::json report_;
  std::shared_ptr<const geometry::Mesh> ground_truth_;  // frame-0 ground truth, when the capture has one
  // editing and time
  SkeletonEditor editor_;
  int frame_ = 0;
  bool playing_ = false, loop_ = true;
  float play_fps_ = 10.f;
  double play_accum_ = 0;
  int selected_bone_ = -1;
  std::string selected_joint_;  // the selected handle's name
  bool show_joint_names_ = true, snap_to_silhouette_ = false;
  bool show_placed_skeleton_ = true, show_tracked_skeleton_ = true;
  MoveMode move_mode_ = MoveMode::kIk;
  float scale_factor_ = 1.05f;
  // jobs
  JobRunner jobs_;
  std::shared_ptr<JobOutputs> job_out_;
  unsigned long poses_seen_ = 0, model_seen_ = 0, skeleton_seen_ = 0;
  std::shared_ptr<const std::vector<Eigen::VectorXd>> live_poses_;
  std::map<std::string, unsigned long> step_skeleton_version_;  // committed edits when each step last ran
  unsigned long committed_edits_ = 0;
  std::set<std::string> plan_stale_;  // steps whose stages a run would redo (refresh_plan_stale)
  std::vector<std::string> plan_run_;  // the stages the loop would compute, in order (same plan)
  std::string silhouettes_key_;       // the silhouettes stage's key, read once per open
  JobState last_job_state_ = JobState::kIdle;
  bool auto_guess_ = false;  // the running job is the automatic guess started at open
  std::optional<pipeline::PlacedSkeleton> auto_fit_;  // the last automatic fit, to judge a placement by
  bool placement_confirmed_ = false;
  // views
  ImageCache cache_;
  std::vector<ImageViewState> views_;
  std::unique_ptr<render::CameraRenderer> renderer_;
  unsigned overlay_program_ = 0, empty_vao_ = 0;
  std::unique_ptr<render::GpuMesh> display_mesh_;
  std::vector<geometry::Vec3f> posed_vertices_;  // display_mesh_'s positions, for the views' silhouettes
  std::unique_ptr<render::Texture> model_texture_;
  std::string display_mesh_key_, posed_key_;
  Shading display_colours_ = Shading::kShaded;  // the false colours the display mesh carries
  int plot_choice_ = 0;  // the Plots page's series: energy, E_sil, Jaccard
  std::optional<ShownPlot> shown_plot_;
  std::string shown_legend_;
  unsigned long posed_version_ = 0;
  Shading shading_ = Shading::kShaded;
  std::vector<float> gt_distance_;  // per model vertex (metres), for kDistanceToGt
  std::string gt_distance_key_;
  std::future<std::pair<std::string, std::vector<float>>> gt_pending_;
  OrbitCamera orbit_;
  std::unique_ptr<render::Framebuffer> viewport_fb_;
  unsigned long viewport_key_version_ = ~0ul;
  std::string viewport_key_;
  std::map<std::string, ScreenJoints> screen_joints_;
  std::string medial_axis_key_;  // the view and frame medial_axis_ belongs to
  cv::Mat medial_axis_;
  struct Drag {
    std::string view;
    int handle = -1;
    Eigen::Vector2d grab_offset = Eigen::Vector2d::Zero();
    Eigen::Vector3d start_point = Eigen::Vector3d::Zero();  // the joint (table frame) when grabbed
  } drag_;
  // questions before destructive actions
  struct Question {
    std::string text, yes_label;
    std::function<void()> yes, no;
  };
  std::optional<Question> question_;
  MaskPaint mask_;
  bool question_shown_ = false;  // its modal is open in ImGui
  bool closing_ = false;         // the window closes once the cancelled job has stopped
  // panels
  RecentList recent_;
  FileBrowser browser_;
  NewCaptureWizard new_capture_;
  bool show_export_ = false;
  int export_format_ = 0, export_texture_size_ = 1024;
  bool export_animation_ = true, export_texture_ = true;
  ExportRequest export_request_;   // what the next export job writes
  unsigned long written_seen_ = 0;
  char export_path_[512] = {};
  std::vector<std::string> messages_;
  std::vector<double> frame_times_;
  bool profile_ = false;  // $TT_STUDIO_PROFILE: print where frame time goes
  std::array<double, 5> profile_sums_{};
  long profile_frames_ = 0;
};

}  // namespace tt::ui
