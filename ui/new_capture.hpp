#pragma once
// File > New capture (issue "Real rigs", item 7): what the operator fills in on the wizard's
// pages, and the steps that turn it into a capture folder. The streams are a video file or a
// folder of photos per camera; the rig comes from a rig file (a capture.json without images) or
// from calibrations made or loaded here (each camera's intrinsics, the first camera's turntable
// calibration, the others' stereo poses from the first). The steps run synchronously; the
// wizard (NewCaptureWizard) runs them on a worker and shows their results.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/calib/board.hpp"
#include "core/calib/calibrate.hpp"
#include "core/calib/turntable.hpp"
#include "core/capture/capture.hpp"
#include "core/capture/stream_import.hpp"
#include "core/util/job.hpp"

namespace tt::ui {

namespace fs = std::filesystem;

struct DraftCamera {
  std::string name;
  bool holdout = false;
  std::string stream;        // a video file or a folder of photos
  std::string intrinsics;    // an intrinsics file; empty when calibrated here from board_images
  std::string board_images;  // a folder of board pictures of this camera
  std::string stereo;        // this camera's pose from the first one's (not for the first)
  std::string stereo_images;        // or: board pictures of this camera ...
  std::string stereo_first_images;  // ... and the first camera's, taken at the same moments (paired in name order)
  std::string background;    // its clean plate (optional; else the key colour is learnt)
  int offset = 0;            // stream frame k is the first camera's frame k - offset
  // results of the steps
  int stream_frames = 0;
  double fps = 0;
  cv::Size stream_size;
  cv::Mat first_image;                             // the stream's first frame
  std::optional<calib::IntrinsicsResult> calibrated;
  std::vector<cv::Mat> board_views;                // each board picture with its detected corners
  std::optional<calib::StereoResult> stereo_calibrated;  // its pose from the first camera, calibrated here
};

/// One camera's segmentation of the previewed frame.
struct SegmentPreview {
  cv::Mat overlay;     // the image with the silhouette tinted and its outline drawn
  double coverage = 0; // share of the image that is subject
  std::string source;  // "clean plate" or the key colour's name
  std::string error;
};

class NewCaptureDraft {
 public:
  NewCaptureDraft();
  std::vector<DraftCamera> cameras;
  std::string rig_file;          // a rig capture.json (or its folder); empty: from calibrations
  std::string turntable_file;    // the first camera's turntable calibration (calibrate turntable --out)
  std::string turntable_images;  // else a folder of pictures of a board lying on the table, one per frame
  double board_thickness_m = 0;
  bool constant_step = false;
  std::string board = "9x6";
  double square_m = 0.025;
  bool charuco = false;
  capture::FrameSelection selection;
  double step_deg = 0;  // != 0: a constant table step instead of the rig's poses
  // The board on the table (core/calib/table_angles.hpp): offsets found from the table angles
  // each camera sees, and frames kept every every_deg of turn with their measured angles.
  bool sync_by_table = false;
  double every_deg = 0;
  std::string angle_camera;
  std::string out;
  bool segment = true;  // write masks/ after the images

  /// Sets a field by name, as the script driver does: rig, turntable, turntable_images, board,
  /// square, charuco, board_thickness, constant_step, every, every_s, frames, first, step_deg,
  /// sync_by_table, every_deg, angle_camera, out, segment, cameras (a count), and
  /// camera.I.FIELD for name, role (reconstruct|holdout),
  /// stream, intrinsics, board_images, stereo, stereo_images, stereo_first_images, background,
  /// offset. False with *error otherwise.
  bool set(const std::string& field, const std::string& value, std::string* error);

  // The steps (InputError for bad input).
  void inspect_streams(const JobContext& ctx);
  void calibrate_intrinsics(size_t camera, const JobContext& ctx);
  void calibrate_turntable(const JobContext& ctx);
  /// Camera `camera`'s pose from the first camera's (a stereo calibration) from their board
  /// pictures of the same moments, with the intrinsics known so far held fixed.
  void calibrate_stereo(size_t camera, const JobContext& ctx);
  /// The rig from the rig file or the calibrations.
  void assemble();
  /// Reads the board in the streams (sync_by_table, every_deg): sets the cameras' offsets and the
  /// frames kept with their angles (until the selection changes).
  void find_by_table(const JobContext& ctx);
  void preview(int frame, const JobContext& ctx);
  /// Writes the capture (images, then masks when `segment`); returns its folder.
  fs::path write(const JobContext& ctx);

  // Results.
  const std::optional<capture::Capture>& rig() const { return rig_; }
  const std::optional<calib::TurntableResult>& turntable() const { return turntable_; }
  const std::vector<SegmentPreview>& previews() const { return previews_; }
  int preview_frame() const { return preview_frame_; }
  /// The table angles of the frames find_by_table() kept (empty otherwise).
  const std::vector<double>& table_angles() const { return table_angles_; }
  /// What find_by_table() found, a line each.
  const std::vector<std::string>& table_notes() const { return table_notes_; }
  /// Forgets the frames find_by_table() kept (the selection was changed).
  void clear_table_frames();
  /// The stream frames the selection keeps (of the first camera), once streams and rig are known.
  std::vector<int> kept_frames() const;
  calib::BoardSpec board_spec() const;

 private:
  capture::StreamImportOptions import_options() const;
  std::optional<capture::Capture> rig_;
  std::optional<calib::TurntableResult> turntable_;
  std::vector<SegmentPreview> previews_;
  int preview_frame_ = -1;
  std::vector<double> table_angles_;  // of selection.frames, when find_by_table() kept them
  std::vector<std::string> table_notes_;
};

/// The folder's image files in name order (InputError when it holds none).
std::vector<fs::path> images_in(const fs::path& dir);

}  // namespace tt::ui
