// Input sanity (input_sanity.hpp) on a capture held in memory: which masks are errors, which are
// warnings naming camera and frames, which cameras are left out; the table poses' ring.
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/silhouette/input_sanity.hpp"
#include "core/util/error.hpp"

using namespace tt;
using namespace tt::silhouette;

namespace {

constexpr int kW = 80, kH = 60;

/// Cameras L, R (reconstruct) and H (holdout) 2.5 m from the table, looking at it; table steps
/// of steps_deg[t - 1] about z.
capture::Capture capture_of(const std::vector<double>& steps_deg) {
  capture::Capture cap;
  for (const char* n : {"L", "R", "H"}) {
    capture::Camera c;
    c.name = n;
    c.role = std::string(n) == "H" ? capture::CameraRole::kHoldout : capture::CameraRole::kReconstruct;
    c.width = kW;
    c.height = kH;
    c.K << 60, 0, 39.5, 0, 60, 29.5, 0, 0, 1;
    c.world_to_camera(2, 3) = 2.5;
    cap.cameras.push_back(c);
  }
  double angle = 0;
  for (size_t t = 0; t <= steps_deg.size(); ++t) {
    if (t > 0) angle += steps_deg[t - 1];
    capture::Frame f;
    f.index = static_cast<int>(t);
    f.table_to_world.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cap.frames.push_back(f);
  }
  return cap;
}

cv::Mat disc() {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8UC1);
  cv::circle(m, {40, 30}, 15, cv::Scalar(255), cv::FILLED);
  return m;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

}  // namespace

TEST(InputSanity, FrameListsAndMaskLooks) {
  EXPECT_EQ(frame_list({0, 1, 2, 3, 7, 9, 10}), "0-3, 7, 9-10");
  EXPECT_EQ(frame_list({5}), "5");
  cv::Mat m = disc();
  m.rowRange(0, 10).colRange(38, 42).setTo(255);  // a neck reaching the top edge
  const MaskLook l = look_at_mask(m);
  EXPECT_NEAR(l.coverage, (cv::countNonZero(m)) / double(kW * kH), 1e-12);
  EXPECT_EQ(l.border_px[0], 4);
  EXPECT_EQ(l.border_px[1] + l.border_px[2] + l.border_px[3], 0);
}

TEST(InputSanity, GoodMasksAndARingGiveNoWarning) {
  const auto cap = capture_of({60, 60, 60, 60, 60});
  const InputFindings f = check_input(cap, {0, 1, 2}, [](int, int) { return disc(); });
  EXPECT_TRUE(f.warnings.empty()) << joined(f.warnings);
  EXPECT_TRUE(f.excluded.empty());
}

TEST(InputSanity, AnEmptyReconstructViewIsAnErrorNamingCameraAndFrames) {
  const auto cap = capture_of({60, 60, 60});
  try {
    check_input(cap, {0, 1, 2}, [](int c, int t) { return c == 1 && t >= 2 ? cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0)) : disc(); });
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera R, frames 2-3: the silhouette is empty"), std::string::npos) << e.what();
  }
  // In the holdout camera it is a warning.
  const InputFindings f =
      check_input(cap, {0, 1, 2}, [](int c, int t) { return c == 2 && t == 1 ? cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0)) : disc(); });
  EXPECT_NE(joined(f.warnings).find("camera H (holdout), frame 1: the silhouette is empty"), std::string::npos) << joined(f.warnings);
}

TEST(InputSanity, FullMasksLeaveTheCameraOutAndEveryCameraFullIsAnError) {
  const auto cap = capture_of({60, 60, 60});
  const cv::Mat white(kH, kW, CV_8UC1, cv::Scalar(255));
  const InputFindings f = check_input(cap, {0, 1, 2}, [&](int c, int) { return c == 0 ? white : disc(); });
  EXPECT_EQ(f.excluded, std::vector<int>{0});
  EXPECT_NE(joined(f.warnings).find("camera L, frames 0-3 (every frame): the silhouette covers nearly the whole image"),
            std::string::npos) << joined(f.warnings);
  EXPECT_THROW(check_input(cap, {0, 1, 2}, [&](int c, int) { return c < 2 ? white : disc(); }), InputError);
}

TEST(InputSanity, ASilhouetteOnTheBorderIsAWarningNamingTheSide) {
  const auto cap = capture_of({60, 60, 60});
  const InputFindings f = check_input(cap, {0, 1}, [](int c, int t) {
    cv::Mat m = disc();
    if (c == 1 && t == 3) m.rowRange(kH - 5, kH).colRange(20, 30).setTo(255);
    return m;
  });
  ASSERT_EQ(f.warnings.size(), 1u) << joined(f.warnings);
  EXPECT_NE(f.warnings[0].find("camera R, frame 3: the silhouette touches the bottom image border"), std::string::npos) << f.warnings[0];
}

TEST(InputSanity, TablePosesThatAreNoRingAreNamedByFrame) {
  const std::string still = joined(check_geometry(capture_of({30, 0, 30, 30})));
  EXPECT_NE(still.find("turntable, frames 2: the table has the previous frame's pose"), std::string::npos) << still;
  const std::string back = joined(check_geometry(capture_of({30, 30, -30, 30})));
  EXPECT_NE(back.find("turntable, frames 3: the table turns back"), std::string::npos) << back;
  const std::string uneven = joined(check_geometry(capture_of({30, 30, 90, 30})));
  EXPECT_NE(uneven.find("turntable, frames 3: the step differs"), std::string::npos) << uneven;
  auto cap = capture_of({30, 30, 30});
  cap.frames[2].table_to_world(0, 3) = 0.05;
  EXPECT_NE(joined(check_geometry(cap)).find("turntable, frames 2: the table's centre moves"), std::string::npos);
  cap = capture_of({30, 30, 30});
  cap.cameras[1].world_to_camera(0, 3) = 10.0;  // looks 10 m beside the table
  EXPECT_NE(joined(check_geometry(cap)).find("camera R: the turntable's axis"), std::string::npos) << joined(check_geometry(cap));
}
