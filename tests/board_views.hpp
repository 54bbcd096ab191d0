#pragma once
// Synthetic views of a calibration board for the calibration and import tests: a flat drawing of
// the board warped into a camera at a known pose, and a board lying on a turning table.
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/board.hpp"
#include "core/capture/capture.hpp"

namespace tt::test {

/// The board image seen by camera K from `rvec`, `tvec` (board frame to camera), by warping a
/// flat drawing of it: the drawing's own homography from board metres to its pixels is found
/// by detecting the board in it, so no drawing convention is assumed.
inline cv::Mat view_of(const cv::Mat& flat, const cv::Mat& board_to_flat, const cv::Matx33d& K, const cv::Vec3d& rvec,
                       const cv::Vec3d& tvec, cv::Size size) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  const cv::Matx33d P(R(0, 0), R(0, 1), tvec[0], R(1, 0), R(1, 1), tvec[1], R(2, 0), R(2, 1), tvec[2]);
  const cv::Mat H = cv::Mat(K * P) * board_to_flat.inv();
  cv::Mat out;
  cv::warpPerspective(flat, out, H, size, cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::GaussianBlur(out, out, cv::Size(3, 3), 0.7);
  return out;
}

/// A camera at `dist` from the table centre, `elev_deg` above the table, looking at the centre:
/// camera_from_table (OpenCV axes: x right, y down, z forward).
inline Eigen::Matrix4d looking_at_table(double dist, double elev_deg) {
  const double e = elev_deg * M_PI / 180.0;
  const Eigen::Vector3d C(0, -dist * std::cos(e), dist * std::sin(e));
  const Eigen::Vector3d z = (-C).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<1, 3>(0, 0) = x.transpose();
  T.block<1, 3>(1, 0) = y.transpose();
  T.block<1, 3>(2, 0) = z.transpose();
  T.block<3, 1>(0, 3) = -T.topLeftCorner<3, 3>() * C;
  return T;
}

/// The view of a board at pose T (board to camera) through K.
inline cv::Mat view_at(const cv::Mat& flat, const cv::Mat& board_to_flat, const cv::Matx33d& K, const Eigen::Matrix4d& T,
                       cv::Size size) {
  cv::Mat R(3, 3, CV_64F), rvec;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = T(r, c);
  cv::Rodrigues(R, rvec);
  return view_of(flat, board_to_flat, K, cv::Vec3d(rvec), cv::Vec3d(T(0, 3), T(1, 3), T(2, 3)), size);
}

inline cv::Mat flat_to_board_homography(const cv::Mat& flat, const calib::BoardSpec& board) {
  const auto seen = calib::detect_board(flat, board);
  if (!seen) return {};
  std::vector<cv::Point2f> xy;
  for (const auto& p : seen->object) xy.emplace_back(p.x, p.y);
  return cv::findHomography(xy, seen->image);
}

/// Photos of the default 9x6 chessboard lying on a table that turns by `angles_deg` (frame k at
/// angles_deg[k] about the table's z from the start; NaN: a frame without the board), seen by K
/// from cam_from_table, written as dir/0000.png, 0001.png, ... with 2 grey levels of noise.
inline void write_table_photos(const std::vector<double>& angles_deg, const cv::Matx33d& K, const Eigen::Matrix4d& cam_from_table,
                               cv::Size size, const std::filesystem::path& dir) {
  const calib::BoardSpec board;
  const cv::Mat flat = calib::draw_board(board, 60);
  const cv::Mat board_to_flat = flat_to_board_homography(flat, board);
  Eigen::Matrix4d table_from_board = Eigen::Matrix4d::Identity();
  table_from_board.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  table_from_board.topRightCorner<3, 1>() = Eigen::Vector3d(-0.09, -0.07, 0.0);
  std::filesystem::create_directories(dir);
  cv::RNG rng(11);
  for (size_t k = 0; k < angles_deg.size(); ++k) {
    cv::Mat img(size, CV_8UC1, cv::Scalar(90));
    if (!std::isnan(angles_deg[k])) {
      Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
      turn.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angles_deg[k] * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      img = view_at(flat, board_to_flat, K, cam_from_table * turn * table_from_board, size);
    }
    cv::Mat noise(img.size(), CV_16S), f;
    rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);
    img.convertTo(f, CV_16S);
    f += noise;
    f.convertTo(img, CV_8U);
    char name[32];
    std::snprintf(name, sizeof name, "%04zu.png", k);
    cv::imwrite((dir / name).string(), img);
  }
}

/// A rig of cameras L and R (800x600, dir/rig/capture.json without images) around a table with a
/// board on it, and each camera's photos (dir/L, dir/R) of the table turning unevenly by 1-2.5
/// degrees a frame; R started filming `r_early` frames before L. Returns the table's angle at
/// each of L's frames.
inline std::vector<double> write_board_rig(const std::filesystem::path& dir, int frames, int r_early) {
  const cv::Matx33d K(900, 0, 401, 0, 900, 298, 0, 0, 1);
  const cv::Size size(800, 600);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> step(1.0, 2.5);
  std::vector<double> truth = {0.0};
  for (int k = 1; k < frames + r_early; ++k) truth.push_back(truth.back() + step(rng));
  tt::capture::Capture rig;
  rig.root = dir / "rig";
  const Eigen::Matrix4d from_table[2] = {tt::test::looking_at_table(0.8, 55), tt::test::looking_at_table(0.9, 35)};
  for (int c = 0; c < 2; ++c) {
    tt::capture::Camera cam;
    cam.name.push_back(c == 0 ? 'L' : 'R');
    cam.width = size.width;
    cam.height = size.height;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) cam.K(r, k) = K(r, k);
    cam.world_to_camera = from_table[c];
    rig.cameras.push_back(cam);
    // L's frame k is the table at truth[r_early + k]; R's frame k at truth[k].
    const auto first = truth.begin() + (c == 0 ? r_early : 0);
    tt::test::write_table_photos(std::vector<double>(first, first + frames), K, from_table[c], size, dir / cam.name);
  }
  rig.frames.push_back({0, Eigen::Matrix4d::Identity()});
  std::filesystem::create_directories(rig.root);
  tt::capture::write_capture_json(rig);
  return std::vector<double>(truth.begin() + r_early, truth.end());
}

}  // namespace tt::test
