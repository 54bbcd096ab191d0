#pragma once
// The studio's File > New capture window: four pages (streams, calibration, frames and
// preview, write) over a NewCaptureDraft, its steps run on a worker of their own (the studio's
// pipeline jobs are not held up), their results shown as images and tables.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ui/gl_texture.hpp"
#include "ui/job_runner.hpp"
#include "ui/new_capture.hpp"

namespace tt::ui {

class NewCaptureWizard {
 public:
  enum Page { kStreams = 0, kCalibration = 1, kFrames = 2, kWrite = 3 };
  static const char* page_name(int p);

  void set_wake(std::function<void()> wake) { runner_.set_wake(std::move(wake)); }
  /// Shows the window on its first page with a fresh draft.
  void open();
  void close() { visible_ = false; }
  bool visible() const { return visible_; }
  int page() const { return page_; }
  void set_page(int p);
  /// Draws the window; returns the written capture's folder once (for the studio to open).
  std::optional<fs::path> draw();

  /// The draft's fields (only while no step runs).
  NewCaptureDraft& draft() { return draft_; }
  /// Starts a step on the worker: inspect, calibrate_intrinsics CAMERA, calibrate_stereo CAMERA,
  /// calibrate_turntable, assemble, preview FRAME, write. False with *error while another runs or for an unknown step.
  bool run(const std::string& step, int arg, std::string* error);
  bool busy() const { return runner_.running(); }
  JobStatus status() const { return runner_.status(); }

 private:
  void take_results();
  void draw_streams();
  void draw_calibration();
  void draw_camera_calibration(size_t i);
  void draw_stereo(size_t i);
  void draw_turntable();
  void draw_frames();
  void draw_top_view();
  void draw_write();
  void draw_status();
  void button_step(const char* label, const std::string& step, int arg = 0);

  NewCaptureDraft draft_;
  JobRunner runner_;
  bool visible_ = false;
  int page_ = kStreams;
  std::string pending_;  // the step whose results are not taken yet
  std::string error_;
  bool rig_from_file_ = false;
  int preview_frame_ = 0;
  std::vector<int> board_view_;  // per camera: the board picture shown
  std::vector<GlTexture> stream_tex_, board_tex_, preview_tex_;
  std::optional<fs::path> written_;
};

}  // namespace tt::ui
