#include "core/calib/rig.hpp"

#include <regex>

#include <Eigen/Dense>

#include <opencv2/core/eigen.hpp>

#include "core/capture/intrinsics_file.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::calib {

namespace {

Eigen::Matrix4d matrix4_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) input_error(where + ": expected a 4x4 matrix");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) input_error(where + ": expected a 4x4 matrix");
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number()) input_error(where + ": expected numbers");
      M(r, c) = j[r][c].get<double>();
    }
  }
  if (!M.allFinite()) input_error(where + ": a number that is not finite");
  return M;
}

}  // namespace

Eigen::Matrix4d read_stereo_pose(const fs::path& file) {
  const cv::FileStorage in = capture::open_opencv_file(file, "an OpenCV stereo file");
  cv::Mat R, T;
  try {
    in["R"] >> R;
    in["T"] >> T;
  } catch (const cv::Exception& e) {
    input_error(file.string() + ": R or T is not a matrix (" + e.msg + ")");
  }
  return stereo_pose(R, T, file.string());
}

Eigen::Matrix4d stereo_pose(cv::Mat R, cv::Mat T, const std::string& where) {
  if (R.empty() || T.empty()) input_error(where + ": no \"R\" and \"T\" (the stereo calibration's relative pose)");
  if (R.rows != 3 || R.cols != 3 || T.total() != 3) input_error(where + ": R must be 3x3 and T 3 values");
  R.convertTo(R, CV_64F);
  T.convertTo(T, CV_64F);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  if ((Re * Re.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || Re.determinant() < 0)
    input_error(where + ": R is not a rotation");
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = Re;
  for (int i = 0; i < 3; ++i) M(i, 3) = T.reshape(1, 3).at<double>(i);
  return M;
}

void read_turntable_file(const fs::path& file, Eigen::Matrix4d& world_to_camera, std::vector<capture::Frame>& frames) {
  const nlohmann::json j = read_json(file);
  if (!j.is_object() || !j.contains("world_to_camera") || !j.contains("frames"))
    input_error(file.string() + ": expected \"world_to_camera\" and \"frames\" (turntable calibrate turntable's output)");
  world_to_camera = matrix4_of(j["world_to_camera"], file.string() + ": world_to_camera");
  frames.clear();
  if (!j["frames"].is_array() || j["frames"].empty()) input_error(file.string() + ": frames: expected a non-empty array");
  for (size_t t = 0; t < j["frames"].size(); ++t) {
    const auto& f = j["frames"][t];
    if (!f.is_object() || !f.contains("table_to_world")) input_error(file.string() + ": frames[" + std::to_string(t) + "]: no table_to_world");
    frames.push_back({static_cast<int>(t), matrix4_of(f["table_to_world"], file.string() + ": frames[" + std::to_string(t) + "]")});
  }
}

capture::Capture assemble_rig(const std::vector<RigCamera>& cameras, const Eigen::Matrix4d& world_to_camera,
                              const std::vector<capture::Frame>& frames) {
  if (cameras.empty()) input_error("rig: no cameras");
  if (frames.empty()) input_error("rig: no table poses");
  static const std::regex name_re("^[A-Za-z0-9_-]+$");
  capture::Capture cap;
  for (const auto& rc : cameras) {
    if (!std::regex_match(rc.name, name_re)) input_error("rig: camera name \"" + rc.name + "\": letters, digits, _ or - only");
    if (cap.camera_index(rc.name) >= 0) input_error("rig: two cameras named " + rc.name);
    if (rc.intrinsics.K.empty()) input_error("rig: camera " + rc.name + " has no intrinsics");
    if (rc.intrinsics.size.width <= 0 || rc.intrinsics.size.height <= 0)
      input_error("rig: camera " + rc.name + ": its intrinsics give no image size (image_width, image_height)");
    capture::Camera c;
    c.name = rc.name;
    c.role = rc.role;
    c.width = rc.intrinsics.size.width;
    c.height = rc.intrinsics.size.height;
    cv::cv2eigen(rc.intrinsics.K, c.K);
    if (!rc.intrinsics.dist.empty()) {
      const cv::Mat d = rc.intrinsics.dist.reshape(1, 1);
      c.distortion.assign(d.begin<double>(), d.end<double>());
    }
    c.world_to_camera = rc.from_table_camera * world_to_camera;
    cap.cameras.push_back(c);
  }
  cap.frames = frames;
  for (size_t t = 0; t < cap.frames.size(); ++t) cap.frames[t].index = static_cast<int>(t);
  return cap;
}

}  // namespace tt::calib
