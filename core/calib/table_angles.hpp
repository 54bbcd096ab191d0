#pragma once
// The turntable's angle along an image stream (issue "Real rigs", item 5), from a board lying on
// (or fixed to) the table and seen by a calibrated camera of the rig: at every frame the board's
// PnP pose, brought into the rig's world (the table frame at frame 0) by the camera's
// world_to_camera, gives the table's angle about z. Every camera that sees the board measures the
// same angle at the same moment, which gives
// - frames kept by angle: one each time the table has turned a further step, so a table that
//   turns unevenly, or stops, still gives evenly spaced views with their measured angles;
// - synchronisation: the frame offset at which a second camera's angles match the first's.
#include <string>
#include <vector>

#include "core/calib/board.hpp"
#include "core/capture/camera.hpp"
#include "core/capture/stream_import.hpp"
#include "core/util/job.hpp"

namespace tt::calib {

/// The table's angle (degrees, counter-clockwise about the table's z seen from above) at every
/// frame of `stream` from `first` on: element i is frame first + i, NaN where the board is not
/// found; unwrapped along the stream (no jump of 360). The angle is that of the board's own x
/// axis (or y, for a board standing with x upright) projected on the table plane.
std::vector<double> table_angle_curve(capture::ImageStream& stream, const capture::Camera& camera, const BoardSpec& board,
                                      int first = 0, const JobContext& ctx = {});

struct TableAngleOptions {
  double every_deg = 10;  // keep a frame each time the table has turned this much more
  int first = 0;          // the stream frame of curve[0]
  int count = 0;          // frames to keep (0: one whole turn, 360 / every_deg)
};

struct TableAngleSelection {
  std::vector<int> frames;          // the stream frames kept, in order
  std::vector<double> angles_deg;   // the table's turn at each from the first (signed)
  int without_board = 0;            // frames of the curve without the board
};

/// For every multiple n * every_deg of the turn from the first frame that shows the board (n =
/// 0), the frame whose angle is nearest to it. InputError naming `stream` when no frame shows
/// the board, when the table turns more than every_deg between two frames that show it, or when
/// fewer than `count` steps are reached.
TableAngleSelection select_by_table_angle(const std::vector<double>& curve, const std::string& stream,
                                          const TableAngleOptions& opt);

struct StreamSync {
  int offset = 0;             // the other stream's frame k + offset was filmed with the first's frame k
  double residual_deg = 0;    // median angle difference at that offset
  int frames_compared = 0;
};

/// The offset (within +-max_shift frames) at which `other`'s angles best match `first`'s (both
/// table_angle_curve()s from stream frame 0). InputError naming `stream` when too few frames of
/// both show the board, or when the match is not unique (a table that does not turn while both
/// cameras see it).
StreamSync sync_by_table_angle(const std::vector<double>& first, const std::vector<double>& other, int max_shift,
                               const std::string& stream);

/// What a stream import takes from the board on the table (`turntable import`, the studio's New
/// capture): offsets found by the angles (sync), frames kept by angle (every_deg > 0).
struct TableAngleImport {
  bool sync = false;
  double every_deg = 0;
  std::string angle_camera;  // whose stream's angles select the frames ("": the rig's first camera)
};

/// Sets opt's sources' offsets (sync: each against the rig's first camera's stream, replacing
/// those given) and opt.selection.frames and opt.angles_deg (every_deg) from the rig's cameras'
/// streams; returns a line per finding. InputError naming the option and camera or stream when
/// they cannot be: every_deg with a constant step, --every or --every-s, a camera without a
/// stream, a stream without the board.
std::vector<std::string> apply_table_angles(const capture::Capture& rig, const BoardSpec& board, const TableAngleImport& t,
                                            capture::StreamImportOptions& opt, const JobContext& ctx = {});

}  // namespace tt::calib
