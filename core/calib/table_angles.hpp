#pragma once
// Frames of a turntable stream kept by the table's angle (issue "Real rigs", item 5): a board
// lying on (or fixed to) the table, seen by one calibrated camera of the rig, gives the table's
// turn at every stream frame (the rotation of the board's PnP pose from the first frame that
// shows it, about the rig's table axis). A frame is kept each time the turn reaches the next
// multiple of a step, so a table that turns unevenly, or stops, still gives evenly spaced views
// with their measured angles.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calib/board.hpp"
#include "core/capture/camera.hpp"
#include "core/capture/stream_import.hpp"
#include "core/util/job.hpp"

namespace tt::calib {

struct TableAngleOptions {
  double every_deg = 10;  // keep a frame each time the table has turned this much more
  int first = 0;          // the first stream frame searched
  int count = 0;          // frames to keep (0: one whole turn, 360 / every_deg)
};

struct TableAngleSelection {
  std::vector<int> frames;          // the stream frames kept, in order
  std::vector<double> angles_deg;   // the table's turn at each, from the first (signed, counter-
                                    // clockwise about the table's z seen from above)
  std::vector<double> pnp_rms_px;   // the board's pose fit at each
  int searched = 0;                 // stream frames read
  int without_board = 0;            // of those, where the board was not found
};

/// Reads `stream` from opt.first on and keeps, for every multiple n * every_deg of the turn, the
/// frame whose angle is nearest to it (the first frame that shows the board is n = 0). `camera`
/// is the rig's camera that filmed the stream: its K and distortion, and its world_to_camera
/// (the world is the table frame at frame 0) for the table's axis. InputError naming the stream
/// when no frame shows the board, when the table turns more than every_deg between two frames
/// that show it, or when fewer than `count` steps are reached.
TableAngleSelection select_by_table_angle(capture::ImageStream& stream, const std::string& stream_name,
                                          const capture::Camera& camera, const BoardSpec& board,
                                          const TableAngleOptions& opt, const JobContext& ctx = {});

/// The signed angle (degrees) of the rotation R about `axis`, in (-180, 180]: positive when R
/// turns counter-clockwise looking down the axis at its tip.
double signed_angle_about(const Eigen::Matrix3d& R, const Eigen::Vector3d& axis);

}  // namespace tt::calib
