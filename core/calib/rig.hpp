#pragma once
// A rig assembled from its calibrations (issue "Real rigs"): every camera's intrinsics, the
// turntable calibration of one camera (its pose in the table frame and the table's pose at every
// frame) and each other camera's fixed pose relative to that one (a stereo calibration). The
// result is a capture without images: `turntable import --rig` fills in its image streams.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/calib/calibrate.hpp"
#include "core/capture/capture.hpp"

namespace tt::calib {

struct RigCamera {
  std::string name;
  capture::CameraRole role = capture::CameraRole::kReconstruct;
  Intrinsics intrinsics;
  /// x_this = from_table_camera * x_table_camera (identity for the table camera itself).
  Eigen::Matrix4d from_table_camera = Eigen::Matrix4d::Identity();
};

/// The right camera's pose from the left one's in a stereo file (OpenCV's R and T: x_R = R x_L + T);
/// InputError naming the file and key.
Eigen::Matrix4d read_stereo_pose(const fs::path& file);
/// The same from R and T themselves (a stereo calibration's); InputError naming `where`.
Eigen::Matrix4d stereo_pose(cv::Mat R, cv::Mat T, const std::string& where);

/// The turntable file of `turntable calibrate turntable` (world_to_camera and capture.json's
/// frames); InputError naming the file and key.
void read_turntable_file(const fs::path& file, Eigen::Matrix4d& world_to_camera, std::vector<capture::Frame>& frames);

/// The capture (cameras in the table frame, one frame per table pose) of cameras[0] placed by
/// world_to_camera, the others by their pose relative to it. InputError for a camera without
/// intrinsics or a name capture.json does not allow.
capture::Capture assemble_rig(const std::vector<RigCamera>& cameras, const Eigen::Matrix4d& world_to_camera,
                              const std::vector<capture::Frame>& frames);

}  // namespace tt::calib
