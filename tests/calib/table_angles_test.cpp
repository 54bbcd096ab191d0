// Frames kept by the table's angle (core/calib/table_angles.hpp): photos of a board on a table
// that turns unevenly, pauses, and loses the board for a frame give one frame per step, the
// nearest to it, with its measured angle; a table that turns too fast between frames is named.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "core/calib/table_angles.hpp"
#include "core/util/error.hpp"
#include "tests/board_views.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

const cv::Matx33d kK(900, 0, 401, 0, 900, 298, 0, 0, 1);
const cv::Size kSize(800, 600);

capture::Camera camera_from(const Eigen::Matrix4d& cam_from_table) {
  capture::Camera c;
  c.name.push_back('L');  // (assigning a literal trips GCC 12's -Wrestrict here)
  c.width = kSize.width;
  c.height = kSize.height;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K(r, k) = kK(r, k);
  c.world_to_camera = cam_from_table;
  return c;
}

// A table turning `sense` (+1 counter-clockwise seen from above) by 1.5-4 degrees a frame, with
// a pause of three frames and a frame where the board is hidden.
std::vector<double> uneven_turn(int frames, int sense, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(1.5, 4.0);
  std::vector<double> a = {0.0};
  for (int k = 1; k < frames; ++k) a.push_back(a.back() + (k >= 10 && k < 13 ? 0.0 : sense * step(rng)));
  return a;
}

}  // namespace

TEST(TableAngles, KeepsTheFrameNearestToEachStepWithItsMeasuredAngle) {
  for (int sense : {+1, -1}) {
    test::TempDir tmp;
    const Eigen::Matrix4d cam_from_table = test::looking_at_table(0.8, 55);
    std::vector<double> truth = uneven_turn(40, sense, 5);
    std::vector<double> drawn = truth;
    drawn[20] = std::numeric_limits<double>::quiet_NaN();
    test::write_table_photos(drawn, kK, cam_from_table, kSize, tmp / "L");
    capture::ImageStream stream(tmp / "L");
    calib::TableAngleOptions opt;
    opt.every_deg = 10;
    opt.count = 9;
    const auto sel = calib::select_by_table_angle(stream, "L", camera_from(cam_from_table), calib::BoardSpec{}, opt);
    ASSERT_EQ(sel.frames.size(), 9u);
    EXPECT_GE(sel.without_board, 1);
    std::printf("sense %+d: %d frames read, %d without the board, last kept at %.2f deg\n", sense, sel.searched, sel.without_board, sel.angles_deg.back());
    EXPECT_EQ(sel.frames[0], 0);
    for (size_t n = 0; n < sel.frames.size(); ++n) {
      const int k = sel.frames[n];
      EXPECT_NE(k, 20) << "the frame without the board";
      EXPECT_NEAR(sel.angles_deg[n], truth[static_cast<size_t>(k)], 0.1) << "step " << n << ", frame " << k;
      // No frame that shows the board lies nearer to the step.
      const double target = sense * 10.0 * static_cast<double>(n);
      for (size_t j = 0; j < truth.size(); ++j) {
        if (j == 20) continue;
        EXPECT_GE(std::abs(truth[j] - target) + 0.1, std::abs(truth[static_cast<size_t>(k)] - target)) << n;
      }
    }
  }
}

TEST(TableAngles, ATableTurningMoreThanAStepBetweenFramesIsNamed) {
  test::TempDir tmp;
  const Eigen::Matrix4d cam_from_table = test::looking_at_table(0.8, 55);
  test::write_table_photos({0, 4, 8, 23, 27}, kK, cam_from_table, kSize, tmp / "L");
  capture::ImageStream stream(tmp / "L");
  calib::TableAngleOptions opt;
  opt.every_deg = 10;
  opt.count = 3;
  try {
    calib::select_by_table_angle(stream, "left.mp4", camera_from(cam_from_table), calib::BoardSpec{}, opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("left.mp4: the table turns 15.0 deg between frames 2 and 3"), std::string::npos) << e.what();
  }
  // Too short a turn for the steps asked.
  opt.every_deg = 5;
  opt.count = 8;
  test::write_table_photos({0, 4, 8, 12, 16}, kK, cam_from_table, kSize, tmp / "short");
  capture::ImageStream short_stream(tmp / "short");
  try {
    calib::select_by_table_angle(short_stream, "s", camera_from(cam_from_table), calib::BoardSpec{}, opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s: the table turns 16.0 deg from frame 0 to 4, 4 of 8 steps of 5.0 deg"),
              std::string::npos) << e.what();
  }
}

TEST(TableAngles, SignedAngleAboutAnAxis) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(calib::signed_angle_about(Eigen::AngleAxisd(0.5, z).toRotationMatrix(), z), 0.5 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(calib::signed_angle_about(Eigen::AngleAxisd(-0.5, z).toRotationMatrix(), z), -0.5 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(calib::signed_angle_about(Eigen::AngleAxisd(0.5, z).toRotationMatrix(), -z), -0.5 * 180 / M_PI, 1e-9);
}
