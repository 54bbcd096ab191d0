// The reconstruct cameras' rotations refined against the silhouettes (ProjectSettings::
// calibration_fit): a rig whose calibration is exact is left as it is; one whose cameras are
// turned by a few tenths of a degree is turned back until its silhouettes agree again.
#include <cstdio>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/pipeline/calibration_fit.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/util/file_io.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/synth/synth.hpp"
#include "tests/test_support.hpp"

namespace pl = tt::pipeline;
using namespace tt;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A small still capture of the mannequin with clean masks and an exact calibration.
capture::Capture small_capture(const fs::path& root) {
  synth::SynthOptions o;
  o.frames = 12;
  o.step_deg = 30;
  o.width = 480;
  o.height = 360;
  o.calib_noise = 0.0;
  o.table_noise_deg = 0.0;
  synth::generate(o, root, {});
  return capture::read_capture(root);
}

silhouette::SilhouetteSet silhouettes(const capture::Capture& cap) {
  std::vector<int> frames;
  for (size_t t = 0; t < cap.frames.size(); ++t) frames.push_back(static_cast<int>(t));
  return silhouette::load_silhouettes(cap, cap.reconstruct_cameras(), frames, 0.f, {}, {});
}

/// Turns camera c about its own axis `axis` by `deg` degrees.
void turn(capture::Capture& cap, int c, const Eigen::Vector3d& axis, double deg) {
  Eigen::Matrix4d d = Eigen::Matrix4d::Identity();
  d.topLeftCorner<3, 3>() = Eigen::AngleAxisd(deg * kDeg, axis).toRotationMatrix();
  cap.cameras[static_cast<size_t>(c)].world_to_camera = d * cap.cameras[static_cast<size_t>(c)].world_to_camera;
}

hull::Options hull_options() {
  hull::Options h;
  h.voxel_m = 0.005;
  return h;
}

}  // namespace

TEST(CalibrationFit, AnExactRigIsLeftAsItIs) {
  test::TempDir dir;
  const capture::Capture cap = small_capture(dir / "capture");
  const pl::CalibrationFit fit = pl::fit_calibration(cap, silhouettes(cap), hull_options(), {});
  std::printf("exact rig: legs' gap %.3f px, %d evaluations\n", fit.gap_before_px, fit.evaluations);
  EXPECT_LT(fit.gap_before_px, pl::kCoherentGapPx);
  EXPECT_FALSE(fit.searched);
  EXPECT_FALSE(fit.applied);
  EXPECT_EQ(fit.evaluations, 1);
  const capture::Capture same = pl::with_calibration(cap, fit);
  for (size_t c = 0; c < cap.cameras.size(); ++c)
    EXPECT_EQ(same.cameras[c].world_to_camera, cap.cameras[c].world_to_camera);
}

TEST(CalibrationFit, TurnedCamerasAreTurnedBackUntilTheSilhouettesAgree) {
  test::TempDir dir;
  capture::Capture cap = small_capture(dir / "capture");
  const std::vector<int> recon = cap.reconstruct_cameras();
  ASSERT_EQ(recon.size(), 2u);
  const int holdout = cap.holdout_cameras().at(0);
  const Eigen::Matrix4d holdout_pose = cap.cameras[static_cast<size_t>(holdout)].world_to_camera;
  turn(cap, recon[0], Eigen::Vector3d::UnitY(), 0.25);  // about 3.5 px sideways at this focal length
  turn(cap, recon[1], Eigen::Vector3d::UnitX(), -0.2);
  const auto sils = silhouettes(cap);
  const pl::CalibrationFit fit = pl::fit_calibration(cap, sils, hull_options(), {});
  std::printf("turned rig: legs' gap %.3f -> %.3f px in %d evaluations (%.1f s); L [%.3f %.3f %.3f], R [%.3f %.3f %.3f] deg\n",
              fit.gap_before_px, fit.gap_after_px, fit.evaluations, fit.seconds, fit.rotation_deg[0].x(),
              fit.rotation_deg[0].y(), fit.rotation_deg[0].z(), fit.rotation_deg[1].x(), fit.rotation_deg[1].y(),
              fit.rotation_deg[1].z());
  ASSERT_TRUE(fit.searched);
  ASSERT_TRUE(fit.applied);
  EXPECT_GT(fit.gap_before_px, pl::kCoherentGapPx);
  EXPECT_LT(fit.gap_after_px, pl::kCoherentGapPx);
  EXPECT_NEAR(fit.rotation_deg[0].y(), -0.25, 0.08);  // the turn undone
  // The record reads back, and only the reconstruct cameras change.
  const pl::CalibrationFit again = pl::CalibrationFit::from_json(fit.to_json());
  const capture::Capture fixed = pl::with_calibration(cap, again);
  EXPECT_EQ(fixed.cameras[static_cast<size_t>(holdout)].world_to_camera, holdout_pose);
  EXPECT_NE(fixed.cameras[static_cast<size_t>(recon[0])].world_to_camera,
            cap.cameras[static_cast<size_t>(recon[0])].world_to_camera);
}

// The sfs stage records the refined rotations and the run uses them; a damaged saved hull makes
// the stage compute afresh from the capture's own cameras (the same rotations, not a second
// turn on top of the first), and the studio's and export's capture carries them.
TEST(CalibrationFit, TheSfsStageRecordsItAndADamagedHullIsRefittedFromTheGivenCameras) {
  test::TempDir dir;
  capture::Capture cap = small_capture(dir / "capture");
  turn(cap, cap.reconstruct_cameras().at(0), Eigen::Vector3d::UnitY(), 0.25);
  turn(cap, cap.reconstruct_cameras().at(1), Eigen::Vector3d::UnitX(), -0.2);
  capture::write_capture_json(cap);  // the rig's calibration is now off; the images are not
  pl::ProjectSettings s;
  const pl::Project p = pl::create_project(dir / "project", dir / "capture", s);
  pl::ReconstructOptions ro;
  ro.settings = s;
  ro.texture = false;
  ro.until = "sfs";
  pl::reconstruct(p, ro, {});
  const nlohmann::json first = read_json(p.path("calibration.json"));
  ASSERT_TRUE(first.at("applied").get<bool>()) << first.dump();
  const pl::CalibrationFit fit = pl::CalibrationFit::from_json(first);
  const capture::Capture seen = pl::project_capture(p);
  EXPECT_EQ(seen.cameras[0].world_to_camera, pl::with_calibration(capture::read_capture(dir / "capture"), fit).cameras[0].world_to_camera);
  fs::resize_file(p.path("sfs_hull.ply"), fs::file_size(p.path("sfs_hull.ply")) / 2);
  pl::reconstruct(p, ro, {});
  const nlohmann::json again = read_json(p.path("calibration.json"));
  EXPECT_EQ(again.at("cameras"), first.at("cameras"));
  EXPECT_DOUBLE_EQ(again.at("gap_before_px").get<double>(), first.at("gap_before_px").get<double>());
}
