#pragma once
// Headless driving (issue 9, item 9): a line-based script run one step per UI frame, with the
// same synthetic mouse and keyboard events an operator would make. One command per line, '#'
// starts a comment:
//   open PATH                      open a capture or project, wait until its views are shown
//   frame N                        set the current frame, wait until its views are shown
//   play | pause                   playback
//   key NAME                       press and release left|right|space|home|end|[|]|ctrl+z|ctrl+y
//   select_joint NAME              select a joint by its name (elbow_l, wrist_r, head_top, ...) or
//                                  a bone's name (the joint at the bone's origin)
//   drag_joint_image CAMERA DX DY  drag the selected joint in CAMERA's image view by (DX, DY)
//                                  screen pixels with mouse events on its drawn position
//   drag_joint_3d DX DY            the same in the 3D viewport
//   undo | redo                    skeleton edit history
//   move_mode ik|lengths           drags keep bone lengths (IK, default) or change them
//   shading shaded|textured|weights|distance
//   start_job STEP                 start a step (see studio_steps())
//   wait_ms N | wait_frames N      keep drawing
//   wait_job [TIMEOUT_MS]          until the job is no longer running (fails on timeout); a
//                                  window draws meanwhile as it would in use (on progress)
//   cancel_job                     request the running job to stop
//   assert_job_stopped_within_ms N fails unless the job stopped within N ms of cancel_job
//   assert_job_state STATE         done|cancelled|failed|running|idle
//   screenshot OUT.png             save the whole studio frame
//   print_joint NAME               "joint NAME x y z" (table frame, full precision): a joint's
//                                  handle, or a bone's origin
//   print_joints                   the same for every joint handle
//   mirror left_to_right|right_to_left   the skeleton panel's Mirror buttons (prints what the
//                                  studio says)
//   snap on|off                    snap-to-silhouette for drags released in camera views
//   print_frame_times              count, median, 95th percentile and max frame time (ms)
//   reset_frame_times              start measuring afresh
//   focus_item WINDOW LABEL        put the keyboard focus on a widget, as Tab would
//   assert_focus WINDOW LABEL      fails unless the keyboard focus is still on it
//   assert_frame N | assert_playing true|false | assert_source auto|edited (the skeleton's label)
//   reset_skeleton | ask_cancel_job | close_window   what the Reset, Cancel and window close
//                                  buttons do (each asks first where it is destructive)
//   confirm yes|no                 answers the studio's question (fails when nothing is asked)
//   assert_no_question
//   export_option NAME VALUE       the export dialog's fields: path, format glb|obj|ply,
//                                  animation|texture true|false, texture_size N
//   export                         the dialog's Export button (asks before overwriting)
//   wait_file REL TIMEOUT_MS       until the project folder holds REL (a stage's output)
//   wait_closed TIMEOUT_MS         until the studio's window has closed (ends the script)
//   new_capture                    File > New capture (a fresh draft, first page)
//   new_capture_set FIELD VALUE    a field of the wizard (NewCaptureDraft::set: rig, board,
//                                  camera.0.stream, camera.1.stereo, out, ...)
//   new_capture_page streams|calibration|frames|write
//   new_capture_run STEP [ARG]     the wizard's buttons: inspect, calibrate_intrinsics CAMERA,
//                                  calibrate_stereo CAMERA (its pose from camera 0's),
//                                  calibrate_turntable, assemble, table_angles (read the board
//                                  on the table: sync_by_table, every_deg), preview FRAME, write
//   new_capture_wait [TIMEOUT_MS]  until the step has ended; fails with its error; prints what
//                                  it found (a write then opens the capture)
//   mask_mode CAMERA|off           paint the shown frame's mask in CAMERA's view (issue 23)
//   brush RADIUS                   the brush radius in image pixels (keys [ and ] also change it)
//   paint|erase CAMERA U V [U V ...]   a brush stroke through image pixels (U, V) with mouse
//                                  events on the view: paint adds to the mask, erase removes;
//                                  prints "stroke CAMERA paint|erase radius R through U V ..."
//                                  with the points as painted (the mouse is on whole screen pixels)
//   mask_undo | mask_redo | mask_save   the mask toolbar's Undo, Redo and Save
//   print_mask CAMERA              "mask CAMERA frame T: N px, unsaved|saved, undo yes|no, ..."
//   plot energy|E_sil|Jaccard      the Results page's plot to show
//   hover_plot X                   the mouse over the shown plot at data x = X (iteration, frame)
//   print_plot                     "plot NAME: N values; y ticks ...; x ticks ...; hovered x X
//                                  value V" (the ticks as labelled, the sample under the mouse)
//   idle SECONDS                   nothing to do for SECONDS, the host waiting for events as a
//                                  window does; prints "idle S s: CPU C s, P% of a core, N frames"
//                                  (the whole process's CPU time)
//   print_job                      "job NAME STATE after S s: P% of the job, phase PHASE, about
//                                  40 s left (41.2 s)" (the last job: time, bar, time left)
//   quit
#include <chrono>
#include <iosfwd>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tt::ui {

class Studio;
class Host;

struct ScriptCommand {
  int line = 0;
  std::string name;
  std::vector<std::string> args;
};

/// Parses a script; tt::InputError naming `where`:line for unknown commands or wrong arguments.
std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& where);

/// Percentile (0..100) of a list of values (nearest rank); 0 when empty.
double percentile(std::vector<double> v, double p);

class ScriptRunner {
 public:
  ScriptRunner(Studio& studio, Host& host, std::vector<ScriptCommand> commands, std::ostream& out);
  /// Before each frame: advances the script. Returns false when it has ended (or failed).
  bool before_frame();
  /// The frame's capture target when this frame must be saved (else nullptr).
  cv::Mat* capture_target() { return want_capture_ ? &capture_ : nullptr; }
  /// After each frame: writes a pending screenshot.
  void after_frame();
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  using Clock = std::chrono::steady_clock;
  void fail(const std::string& why);
  void next();
  int step_checks(const ScriptCommand& c);
  int step_joints(const ScriptCommand& c);
  int step_new_capture(const ScriptCommand& c);
  int step_masks(const ScriptCommand& c);
  int step_results(const ScriptCommand& c);
  bool stroke(const ScriptCommand& c);
  bool drag(const std::string& view, double dx, double dy);

  Studio& studio_;
  Host& host_;
  std::vector<ScriptCommand> cmds_;
  std::ostream& out_;
  size_t pc_ = 0;
  int phase_ = 0;
  Clock::time_point phase_start_;
  double drag_x0_ = 0, drag_y0_ = 0;
  int key_ = 0;
  Clock::time_point cancel_time_;
  bool want_capture_ = false;
  std::string capture_path_;
  cv::Mat capture_;
  size_t frame_times_from_ = 0;
  double cpu_from_ = 0;
  double idle_cpu0_ = 0;
  size_t idle_frames0_ = 0;
  std::string error_;
};

}  // namespace tt::ui
