#pragma once
// A real rig's files made from a synthetic capture, for the import and New capture tests: each
// camera's frames as a lossless video (with blank frames between, and a late start where asked),
// and the calibration files a rig would have (intrinsics per camera, stereo poses from the first
// camera, the first camera's turntable file).
#include <filesystem>
#include <map>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/videoio.hpp>

#include "core/calib/calibrate.hpp"
#include "core/capture/capture.hpp"
#include "core/util/file_io.hpp"

namespace tt::test {

/// Camera c's frames as an FFV1 video: `lead` blank frames, then each frame followed by a blank
/// one (so that every second video frame from `lead` on is a capture frame).
inline void write_stream_video(const capture::Capture& cap, int c, int lead, const std::filesystem::path& file) {
  const auto& cam = cap.cameras[static_cast<size_t>(c)];
  cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 25, {cam.width, cam.height}, true);
  ASSERT_TRUE(w.isOpened());
  const cv::Mat blank(cam.height, cam.width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int k = 0; k < lead; ++k) w.write(blank);
  for (size_t t = 0; t < cap.frames.size(); ++t) {
    w.write(cap.load_image(c, static_cast<int>(t)));
    w.write(blank);
  }
}

struct RigFiles {
  std::map<std::string, std::filesystem::path> intrinsics, stereo;  // by camera (stereo: not the first)
  std::filesystem::path turntable;
};

inline calib::Intrinsics intrinsics_of(const capture::Camera& c) {
  calib::Intrinsics in;
  in.size = {c.width, c.height};
  cv::eigen2cv(c.K, in.K);
  in.dist = cv::Mat::zeros(1, 5, CV_64F);
  return in;
}

inline nlohmann::json rows_of(const Eigen::Matrix4d& M) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) j.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return j;
}

/// The calibration files of the capture's rig, written into `dir`.
inline RigFiles write_rig_files(const capture::Capture& cap, const std::filesystem::path& dir) {
  RigFiles f;
  const auto& first = cap.cameras[0];
  for (const auto& c : cap.cameras) {
    f.intrinsics[c.name] = dir / (c.name + ".yml");
    calib::write_intrinsics(f.intrinsics[c.name], intrinsics_of(c));
    if (c.name == first.name) continue;
    calib::StereoResult st;
    st.left = intrinsics_of(first);
    st.right = intrinsics_of(c);
    const Eigen::Matrix4d rel = c.world_to_camera * first.world_to_camera.inverse();
    cv::eigen2cv(Eigen::Matrix3d(rel.topLeftCorner<3, 3>()), st.R);
    cv::eigen2cv(Eigen::Vector3d(rel.topRightCorner<3, 1>()), st.T);
    f.stereo[c.name] = dir / (first.name + c.name + ".yml");
    calib::write_stereo(f.stereo[c.name], st);
  }
  nlohmann::json table = {{"world_to_camera", rows_of(first.world_to_camera)}, {"frames", nlohmann::json::array()}};
  for (const auto& fr : cap.frames) table["frames"].push_back({{"table_to_world", rows_of(fr.table_to_world)}});
  f.turntable = dir / "table.json";
  write_json_atomic(f.turntable, table);
  return f;
}

}  // namespace tt::test
