#pragma once
// The turntable's pose at every frame from a board lying on (or fixed to) the table (paper
// Sec. 4), seen by one calibrated camera: the board's pose per frame (PnP), the rotation axis
// common to all of them (least squares over every frame's rotation relative to frame 0), the
// axis point on the board's plane, and each frame's angle about the axis. Everything is then
// expressed in the table frame of docs/capture_format.md: z the axis pointing up, z = 0 the
// table top (the board's plane lowered by the board's thickness), x the board's x at frame 0;
// the world frame is the table frame at frame 0.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/calib/board.hpp"
#include "core/calib/calibrate.hpp"
#include "core/util/job.hpp"

namespace tt::calib {

struct TurntableOptions {
  double board_thickness_m = 0;  // the table top lies this far below the board's surface
  bool constant_step = false;    // angles on a line (frame t at angle t * step)
};

struct TurntableFrame {
  std::string image;
  double angle_deg = 0;      // about the axis, from frame 0 (counter-clockwise seen from above)
  double pnp_rms_px = 0;     // the board's own pose fit
  double model_rms_px = 0;   // the board through the fitted table motion
};

struct TurntableResult {
  Eigen::Matrix4d world_to_camera = Eigen::Matrix4d::Identity();  // the camera in the table frame at frame 0
  Eigen::Vector3d axis_camera = Eigen::Vector3d::UnitZ();          // the axis in the camera frame
  double step_deg = 0;       // the fitted constant step (reported always)
  double tilt_deg = 0;       // angle between the axis and the board's normal
  std::vector<TurntableFrame> frames;
  /// Frame t's table_to_world (a rotation about z by angle_deg).
  Eigen::Matrix4d table_to_world(size_t t) const;
};

/// From one image per frame, in frame order (every one must show the board; InputError naming
/// the first that does not). Needs at least three frames and some rotation.
TurntableResult calibrate_turntable(const std::vector<fs::path>& images, const BoardSpec& board, const Intrinsics& cam,
                                    const TurntableOptions& opt = {}, const JobContext& ctx = {});

/// {"world_to_camera", "axis_camera", "step_deg", "tilt_deg", "frames": [{"index",
/// "table_to_world", "angle_deg", "pnp_rms_px", "model_rms_px", "image"}]}: the frames array
/// is capture.json's.
nlohmann::json turntable_json(const TurntableResult& r);

}  // namespace tt::calib
