// The noise knobs (table-angle and calibration noise, each its own) and capture.json's record
// of every generator option.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/capture/capture.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;

TEST(SynthNoise, TableAnglesAreOffWhileCaptureJsonReportsTheNominalOnes) {
  test::TempDir dir;
  auto o = test::small_options(4, 200, 150, synth::MotionKind::kStill, 3);
  o.table_noise_deg = 0.5;
  synth::generate(o, test::test_subject(), dir / "t", JobContext{});
  const auto cap = capture::read_capture(dir / "t");
  EXPECT_NEAR(capture::estimate_turntable_motion(cap).step_deg, 12.0, 1e-6);  // nominal
  const auto gen = read_json(dir / "t" / "capture.json")["generator"];
  ASSERT_TRUE(gen.contains("table_noise"));
  EXPECT_EQ(gen["table_noise"]["sigma_deg"], 0.5);
  EXPECT_FALSE(gen.contains("calibration_noise"));
  const auto errors = gen["table_noise"]["angle_error_deg"];
  const auto angles = read_json(dir / "t" / "ground_truth" / "cameras.json")["table_angles_deg"];
  ASSERT_EQ(errors.size(), 4u);
  ASSERT_EQ(angles.size(), 4u);
  double biggest = 0;
  capture::Capture truth = cap;
  for (int t = 0; t < 4; ++t) {
    const double e = errors[static_cast<size_t>(t)].get<double>();
    biggest = std::max(biggest, std::abs(e));
    EXPECT_LT(std::abs(e), 5 * 0.5);
    EXPECT_NEAR(angles[static_cast<size_t>(t)].get<double>(), 12.0 * t + e, 1e-9);
    truth.frames[static_cast<size_t>(t)].table_to_world.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd((12.0 * t + e) * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  EXPECT_GT(biggest, 0.05);
  // The masks are the ground truth seen at the true angles, not at the nominal ones.
  const double iou_true = test::worst_reprojection_iou(truth), iou_nominal = test::worst_reprojection_iou(cap);
  std::printf("table noise 0.5 deg: worst IoU at the true angles %.5f, at the nominal ones %.5f\n", iou_true, iou_nominal);
  EXPECT_GT(iou_true, 0.995);
  EXPECT_LT(iou_nominal, iou_true);
}

TEST(SynthNoise, CalibrationNoiseIsItsOwnKnob) {
  test::TempDir dir;
  auto o = test::small_options(1, 96, 72, synth::MotionKind::kStill, 3);
  o.calib_noise = 2.0;  // without any other noise
  synth::generate(o, test::test_subject(), dir / "c", JobContext{});
  const auto gen = read_json(dir / "c" / "capture.json")["generator"];
  EXPECT_EQ(gen["noise"], "none");
  EXPECT_EQ(gen["calibration_noise"]["principal_point_px"], 1.0);
  EXPECT_FALSE(gen.contains("table_noise"));
  const auto reported = read_json(dir / "c" / "capture.json")["cameras"];
  const auto truth = read_json(dir / "c" / "ground_truth" / "cameras.json")["cameras"];
  EXPECT_NE(reported.dump(), truth.dump());
  // Realistic noise with both knobs at 0: masks and colours are noisy, the rig is exact.
  o.noise = synth::NoiseKind::kRealistic;
  o.calib_noise = 0.0;
  o.table_noise_deg = 0.0;
  synth::generate(o, test::test_subject(), dir / "n", JobContext{});
  const auto g2 = read_json(dir / "n" / "capture.json")["generator"];
  EXPECT_FALSE(g2.contains("calibration_noise"));
  EXPECT_FALSE(g2.contains("table_noise"));
  EXPECT_EQ(read_json(dir / "n" / "capture.json")["cameras"].dump(),
            read_json(dir / "n" / "ground_truth" / "cameras.json")["cameras"].dump());
  auto bad = o;
  bad.table_noise_deg = -1.0;
  EXPECT_THROW(synth::generate(bad, test::test_subject(), dir / "x", JobContext{}), InputError);
}

TEST(SynthOptionsRecord, TheGeneratorBlockRecordsEveryOption) {
  test::TempDir dir;
  auto o = test::small_options(1, 96, 72, synth::MotionKind::kPlaid);
  synth::generate(o, test::test_subject(), dir / "g", JobContext{});
  const auto g = read_json(dir / "g" / "capture.json")["generator"];
  for (const char* key : {"subject", "motion", "amplitude_deg", "arms", "layout", "render", "mask_rule", "noise", "seed",
                          "step_deg"})
    EXPECT_TRUE(g.contains(key)) << key;
  EXPECT_EQ(g["arms"], "a");
  EXPECT_EQ(g["layout"], "standard");
  EXPECT_EQ(g["render"], "ideal");
  EXPECT_EQ(g["amplitude_deg"]["elbow"], 20.0);  // plaid: twice wobble
  EXPECT_EQ(g["mask_rule"], "pixel centre");
}
