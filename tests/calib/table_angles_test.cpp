// The table's angle along a stream (core/calib/table_angles.hpp): photos of a board on a table
// that turns unevenly, pauses, and loses the board for a frame give one frame per step, the
// nearest to it, with its measured angle; a table that turns too fast between frames is named;
// two cameras filming the same turn are synchronised by the angles they both see.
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
    const std::vector<double> curve = calib::table_angle_curve(stream, camera_from(cam_from_table), calib::BoardSpec{});
    ASSERT_EQ(curve.size(), truth.size());
    EXPECT_TRUE(std::isnan(curve[20]));
    calib::TableAngleOptions opt;
    opt.every_deg = 10;
    opt.count = 9;
    const auto sel = calib::select_by_table_angle(curve, "L", opt);
    ASSERT_EQ(sel.frames.size(), 9u);
    std::printf("sense %+d: last kept at %.2f deg, %d frames without the board\n", sense, sel.angles_deg.back(), sel.without_board);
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
  // Curves as table_angle_curve gives them (degrees per frame; NaN: no board).
  const auto error_of = [](const std::vector<double>& curve, double every, int count, int first) -> std::string {
    calib::TableAngleOptions opt;
    opt.every_deg = every;
    opt.count = count;
    opt.first = first;
    try {
      calib::select_by_table_angle(curve, "left.mp4", opt);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error_of({0, 4, 8, 23, 27}, 10, 3, 100),
            "left.mp4: the table turns 15.0 deg between frames 102 and 103, more than --every-deg 10.0 (or the board's "
            "pose flipped there)");
  EXPECT_EQ(error_of({0, 4, 8, 12, 16}, 5, 8, 0), "left.mp4: the table turns 16.0 deg from frame 0 to 4, 4 of 8 steps of 5.0 deg");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of({nan, nan}, 5, 8, 0), "left.mp4: no frame from 0 on shows the board");
}

TEST(TableAngles, TwoCamerasFilmingOneTurnAreSynchronisedByTheAnglesTheySee) {
  test::TempDir tmp;
  // The table turns unevenly; camera R (another pose, its own lens) started filming 3 frames
  // before L, so R's frame k + 3 is L's frame k; each misses the board in a frame.
  const std::vector<double> truth = uneven_turn(24, +1, 9);
  const Eigen::Matrix4d l_from_table = test::looking_at_table(0.8, 55);
  Eigen::Matrix4d r_from_table = test::looking_at_table(0.9, 40);
  Eigen::Matrix4d spin = Eigen::Matrix4d::Identity();  // R looks from 20 degrees further round
  spin.topLeftCorner<3, 3>() = Eigen::AngleAxisd(-20 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r_from_table = r_from_table * spin;
  std::vector<double> l = truth, r = {truth[0] - 4.5, truth[0] - 3, truth[0] - 1.5};
  r.insert(r.end(), truth.begin(), truth.end() - 3);
  l[7] = std::numeric_limits<double>::quiet_NaN();
  r[15] = std::numeric_limits<double>::quiet_NaN();
  test::write_table_photos(l, kK, l_from_table, kSize, tmp / "L");
  test::write_table_photos(r, kK, r_from_table, kSize, tmp / "R");
  capture::ImageStream ls(tmp / "L"), rs(tmp / "R");
  const auto lc = calib::table_angle_curve(ls, camera_from(l_from_table), calib::BoardSpec{});
  const auto rc = calib::table_angle_curve(rs, camera_from(r_from_table), calib::BoardSpec{});
  // Both measure the table's angle in the rig's world: the same at the same moment.
  EXPECT_NEAR(rc[3 + 10] - lc[10], 0.0, 0.1);
  const auto sync = calib::sync_by_table_angle(lc, rc, 10, "right.mp4");
  std::printf("offset %d, median %.3f deg apart over %d frames\n", sync.offset, sync.residual_deg, sync.frames_compared);
  EXPECT_EQ(sync.offset, 3);
  EXPECT_LT(sync.residual_deg, 0.1);
  // A table that stands still while both film it cannot tell the offset.
  const std::vector<double> still(20, 12.0);
  try {
    calib::sync_by_table_angle(still, still, 5, "right.mp4");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("right.mp4: the table angles match at more than one offset"), std::string::npos)
        << e.what();
  }
}
