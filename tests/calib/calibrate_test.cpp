// Calibration: OpenCV's own stereo sample photos give OpenCV's answer; a ChArUco board seen by a
// known camera (synthetic views) gives that camera back; files round-trip; bad input is named.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/calibrate.hpp"
#include "core/calib/turntable.hpp"
#include "core/capture/intrinsics_file.hpp"
#include "core/util/error.hpp"
#include "tests/board_views.hpp"
#include "tests/test_support.hpp"

using namespace tt;
using namespace tt::calib;
using tt::test::flat_to_board_homography;
using tt::test::looking_at_table;
using tt::test::view_at;
using tt::test::view_of;

namespace {

std::vector<fs::path> sample_images(const std::string& side) {
  std::vector<fs::path> v;
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    char name[32];
    std::snprintf(name, sizeof name, "%s%02d.jpg", side.c_str(), i);
    v.push_back(test::shared_data() / "opencv_calib" / name);
  }
  return v;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST(CalibrateIntrinsics, OpenCvSampleLeftCameraGivesOpenCvsAnswer) {
  TT_REQUIRE_SHARED("opencv_calib/left_intrinsics.yml");
  BoardSpec board;  // 9x6 inner corners, 25 mm
  const IntrinsicsResult r = calibrate_intrinsics(sample_images("left"), board);
  const Intrinsics ref = read_intrinsics(test::shared_data() / "opencv_calib/left_intrinsics.yml");
  const auto& K = r.camera.K;
  std::printf("fx %.2f fy %.2f cx %.2f cy %.2f rms %.3f (OpenCV: %.2f %.2f %.2f %.2f rms %.3f)\n", K.at<double>(0, 0),
              K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), r.camera.rms, ref.K.at<double>(0, 0),
              ref.K.at<double>(1, 1), ref.K.at<double>(0, 2), ref.K.at<double>(1, 2), ref.rms);
  for (auto [i, j] : {std::pair{0, 0}, {1, 1}, {0, 2}, {1, 2}}) EXPECT_LT(rel(K.at<double>(i, j), ref.K.at<double>(i, j)), 0.01);
  EXPECT_LT(r.camera.rms, 0.5);
  EXPECT_EQ(r.camera.size, cv::Size(640, 480));
  for (const auto& v : r.views) EXPECT_TRUE(v.used) << v.name << ": " << v.why;
  // Written and read back (OpenCV's keys), and read as a capture camera's intrinsics.
  test::TempDir tmp;
  write_intrinsics(tmp / "left.yml", r.camera);
  const Intrinsics back = read_intrinsics(tmp / "left.yml");
  EXPECT_LT(cv::norm(back.K - r.camera.K), 1e-9);
  EXPECT_LT(cv::norm(back.dist - r.camera.dist), 1e-12);
  EXPECT_NEAR(back.rms, r.camera.rms, 1e-12);
  capture::Camera cam;
  capture::read_intrinsics_file(tmp / "left.yml", cam);
  EXPECT_EQ(cam.width, 640);
  EXPECT_NEAR(cam.K(0, 0), K.at<double>(0, 0), 1e-9);
  EXPECT_EQ(cam.distortion.size(), 5u);
}

TEST(CalibrateStereo, OpenCvSamplePairsGiveARepeatableBaseline) {
  TT_REQUIRE_SHARED("opencv_calib/stereo_calib.xml");
  std::vector<fs::path> left, right;
  read_pair_list(test::shared_data() / "opencv_calib/stereo_calib.xml", left, right);
  ASSERT_EQ(left.size(), 13u);
  const BoardSpec board;
  const StereoResult a = calibrate_stereo(left, right, board, nullptr, nullptr);
  const StereoResult b = calibrate_stereo(left, right, board, nullptr, nullptr);
  std::printf("baseline %.5f m, rms %.3f px, T = [%.4f %.4f %.4f]\n", a.baseline_m, a.rms, a.T.at<double>(0),
              a.T.at<double>(1), a.T.at<double>(2));
  EXPECT_LT(rel(b.baseline_m, a.baseline_m), 0.001);
  EXPECT_GT(a.baseline_m, 0.05);  // the sample's cameras are about 8 cm apart, side by side
  EXPECT_LT(a.baseline_m, 0.12);
  EXPECT_GT(std::abs(a.T.at<double>(0)), 0.9 * a.baseline_m);
  EXPECT_LT(a.rms, 1.0);
  EXPECT_NEAR(cv::determinant(a.R), 1.0, 1e-9);
}

TEST(CalibrateIntrinsics, CharucoViewsOfAKnownCameraGiveItBack) {
  BoardSpec board;
  board.kind = BoardSpec::Kind::kCharuco;
  board.size = {7, 5};
  board.square_m = 0.04;
  const cv::Mat flat = draw_board(board, 80);
  const auto seen = detect_board(flat, board);
  ASSERT_TRUE(seen);
  std::vector<cv::Point2f> xy;
  for (const auto& p : seen->object) xy.emplace_back(p.x, p.y);
  const cv::Mat board_to_flat = cv::findHomography(xy, seen->image);
  const cv::Matx33d K(820, 0, 330, 0, 810, 235, 0, 0, 1);
  const cv::Size size(640, 480);
  test::TempDir tmp;
  std::vector<fs::path> files;
  const std::vector<std::pair<cv::Vec3d, cv::Vec3d>> poses = {
      {{0.1, 0.2, 0.05}, {-0.12, -0.08, 0.55}}, {{-0.35, 0.1, 0.1}, {-0.13, -0.1, 0.6}},
      {{0.3, -0.3, -0.1}, {-0.15, -0.06, 0.65}}, {{0.05, 0.45, 0.2}, {-0.1, -0.1, 0.6}},
      {{-0.4, -0.35, 0.0}, {-0.12, -0.07, 0.7}}, {{0.5, 0.1, -0.2}, {-0.14, -0.12, 0.6}}};
  for (size_t i = 0; i < poses.size(); ++i) {
    files.push_back(tmp / ("view" + std::to_string(i) + ".png"));
    cv::imwrite(files.back().string(), view_of(flat, board_to_flat, K, poses[i].first, poses[i].second, size));
  }
  cv::imwrite((tmp / "blank.png").string(), cv::Mat(size, CV_8UC1, cv::Scalar(128)));
  files.push_back(tmp / "blank.png");
  IntrinsicsOptions opt;
  opt.zero_tangential = true;
  const IntrinsicsResult r = calibrate_intrinsics(files, board, opt);
  const auto& k = r.camera.K;
  std::printf("ChArUco: fx %.2f fy %.2f cx %.2f cy %.2f rms %.3f\n", k.at<double>(0, 0), k.at<double>(1, 1),
              k.at<double>(0, 2), k.at<double>(1, 2), r.camera.rms);
  EXPECT_LT(rel(k.at<double>(0, 0), 820), 0.01);
  EXPECT_LT(rel(k.at<double>(1, 1), 810), 0.01);
  EXPECT_LT(std::abs(k.at<double>(0, 2) - 330), 5.0);
  EXPECT_LT(std::abs(k.at<double>(1, 2) - 235), 5.0);
  EXPECT_LT(r.camera.rms, 0.5);
  ASSERT_EQ(r.views.size(), files.size());
  EXPECT_FALSE(r.views.back().used);
  EXPECT_EQ(r.views.back().why, "no ArUco marker found");
}

TEST(CalibrateIntrinsics, BadInputIsNamed) {
  test::TempDir tmp;
  cv::imwrite((tmp / "blank.png").string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(200)));
  try {
    calibrate_intrinsics({tmp / "blank.png"}, BoardSpec{});
    FAIL() << "no board, no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blank.png: no 9x6 chessboard found"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibrate_intrinsics({tmp / "missing.png"}, BoardSpec{}), InputError);
  EXPECT_THROW(parse_board_size("9by6"), InputError);
  EXPECT_EQ(parse_board_size("9x6"), cv::Size(9, 6));
  std::FILE* f = std::fopen((tmp / "bad.yml").c_str(), "w");
  std::fputs("%YAML:1.0\ncamera_matrix: 3\n", f);
  std::fclose(f);
  EXPECT_THROW(read_intrinsics(tmp / "bad.yml"), InputError);
}

TEST(CalibrateTurntable, ABoardOnTheTableGivesItsAxisAndAngles) {
  const BoardSpec board;  // 9x6 chessboard, 25 mm
  const cv::Matx33d K(900, 0, 401, 0, 900, 298, 0, 0, 1);
  const cv::Size size(800, 600);
  const Eigen::Matrix4d cam_from_table = looking_at_table(0.8, 55);
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0.0, 0.4);
  test::TempDir tmp;
  std::vector<double> truth;
  for (int t = 0; t < 7; ++t) truth.push_back(t == 0 ? 0.0 : 10.0 * t + jitter(rng));  // an uneven table
  test::write_table_photos(truth, K, cam_from_table, size, tmp / "table");
  std::vector<fs::path> files;
  for (size_t t = 0; t < truth.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "%04zu.png", t);
    files.push_back(tmp / "table" / name);
  }
  Intrinsics cam;
  cam.size = size;
  cam.K = cv::Mat(K);
  cam.dist = cv::Mat::zeros(1, 5, CV_64F);
  const TurntableResult r = calibrate_turntable(files, board, cam);
  const Eigen::Vector3d true_axis = cam_from_table.block<3, 1>(0, 2);
  const double axis_err = std::acos(std::min(1.0, r.axis_camera.dot(true_axis))) * 180 / M_PI;
  double worst = 0;
  for (size_t t = 0; t < truth.size(); ++t) worst = std::max(worst, std::abs(r.frames[t].angle_deg - truth[t]));
  std::printf("axis %.4f deg off, worst angle %.4f deg off, step %.3f deg, tilt %.3f deg, model rms %.3f px\n", axis_err,
              worst, r.step_deg, r.tilt_deg, r.frames.back().model_rms_px);
  EXPECT_LT(axis_err, 0.2);
  EXPECT_LT(worst, 0.1);
  // The table frame: the camera where it was put, the origin on the axis at the table top.
  EXPECT_LT((r.world_to_camera.topRightCorner<3, 1>() - cam_from_table.topRightCorner<3, 1>()).norm(), 0.005);
  for (const auto& f : r.frames) EXPECT_LT(f.model_rms_px, 1.0);
  const auto j = turntable_json(r);
  EXPECT_EQ(j.at("frames").size(), 7u);
  // A frame without the board is named.
  cv::imwrite((tmp / "blank.png").string(), cv::Mat(size, CV_8UC1, cv::Scalar(90)));
  std::vector<fs::path> with_blank = files;
  with_blank[4] = tmp / "blank.png";
  try {
    calibrate_turntable(with_blank, board, cam);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blank.png: no 9x6 chessboard found"), std::string::npos) << e.what();
  }
}

// The two chessboard detectors list the corners from opposite ends; a 9x6 board (a dark and a
// light corner square) is listed from its dark corner in every view, whichever detector found it
// (the oblique views here are found by the sector-based one only), so that each view gives the
// board the same pose.
TEST(BoardDetect, CornersStartAtTheDarkCornerInEveryView) {
  const BoardSpec board;
  const cv::Matx33d K(900, 0, 401, 0, 900, 298, 0, 0, 1);
  test::TempDir tmp;
  const std::vector<double> turns = {0.0, 3.0, 6.0, 100.0, 190.0};
  test::write_table_photos(turns, K, looking_at_table(0.9, 35), cv::Size(800, 600), tmp / "views");
  int views = 0, plain_found = 0;
  for (size_t i = 0; i < turns.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04zu.png", i);
    const cv::Mat view = cv::imread((tmp / "views" / name).string(), cv::IMREAD_GRAYSCALE);
    std::vector<cv::Point2f> plain;
    plain_found += cv::findChessboardCorners(view, board.size, plain, 0);
    const auto v = detect_board(view, board);
    if (!v) continue;
    ++views;
    const cv::Point2f c0 = v->image[0], e1 = v->image[1] - c0, e2 = v->image[9] - c0;
    cv::Mat corner, beside;
    cv::getRectSubPix(view, cv::Size(3, 3), c0 - 0.5f * (e1 + e2), corner, CV_32F);
    cv::getRectSubPix(view, cv::Size(3, 3), c0 + 0.5f * (e1 - e2), beside, CV_32F);
    EXPECT_LT(cv::mean(corner)[0] + 60, cv::mean(beside)[0]) << "turn " << turns[i];
  }
  std::printf("%d of %zu views found, %d of them by a plain threshold\n", views, turns.size(), plain_found);
  EXPECT_EQ(views, static_cast<int>(turns.size()));
  EXPECT_LT(plain_found, views) << "no view needed the sector-based detector";
}
