// File > New capture, driven headless by a script as an operator would click through it: a
// rig's videos (one camera started late) and calibration files become a capture with masks,
// which the studio opens; the images are the synthetic capture's own. With OpenCV's sample
// photos the intrinsics are calibrated in the wizard itself. Screenshots of every page go to
// the test output folder (docs/screenshots/new_capture_*.png are made this way).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/board_views.hpp"
#include "tests/rig_files.hpp"
#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

std::string shot(const std::string& page) {
  return "screenshot " + (tt::test::output_dir() / ("new_capture_" + page + ".png")).string() + "\n";
}

// The OpenCV stereo sample's pictures of one side (left01.jpg ... left14.jpg, 10 missing) in `dir`.
void copy_opencv_samples(const std::string& side, const fs::path& dir) {
  fs::create_directories(dir);
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
    const std::string name = side + (i < 10 ? "0" : "") + std::to_string(i) + ".jpg";
    fs::copy_file(tt::test::shared_data() / "opencv_calib" / name, dir / name);
  }
}

}  // namespace

TEST(NewCapture, VideosAndCalibrationFilesBecomeACaptureTheStudioOpens) {
  tt::test::TempDir tmp;
  setenv("XDG_CONFIG_HOME", (tmp / "config").c_str(), 1);
  const fs::path cap_dir = tmp / "cap";
  const auto s = tt::test::run_cli("synth --frames 4 --size 320x240 --quiet --out " + cap_dir.string());
  ASSERT_EQ(s.status, 0) << s.out;
  const auto cap = tt::capture::read_capture(cap_dir);
  const auto files = tt::test::write_rig_files(cap, tmp.path());
  std::string script = "new_capture\nnew_capture_set cameras 3\n";
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    const std::string& name = cap.cameras[c].name;
    const fs::path video = tmp / (name + ".avi");
    tt::test::write_stream_video(cap, static_cast<int>(c), name == "R" ? 1 : 0, video);
    const std::string k = "new_capture_set camera." + std::to_string(c) + ".";
    script += k + "name " + name + "\n" + k + "stream " + video.string() + "\n" + k + "intrinsics " +
              files.intrinsics.at(name).string() + "\n" + k + "background " + cap.background_path(static_cast<int>(c)).string() + "\n";
    if (c > 0) script += k + "stereo " + files.stereo.at(name).string() + "\n";
    if (name == "R") script += k + "offset 1\n";
    if (cap.cameras[c].is_holdout()) script += k + "role holdout\n";
  }
  const fs::path out = tmp / "made";
  script += "new_capture_set turntable " + files.turntable.string() + "\nnew_capture_set every 2\n"
            "new_capture_run inspect\nnew_capture_wait 60000\n" + shot("streams") +
            "new_capture_page calibration\nnew_capture_run assemble\nnew_capture_wait 60000\n" + shot("calibration") +
            "new_capture_page frames\nnew_capture_run preview 2\nnew_capture_wait 60000\n" + shot("frames") +
            "new_capture_page write\nnew_capture_set out " + out.string() + "\n" + shot("write") +
            "new_capture_run write\nnew_capture_wait 120000\nwait_frames 3\n" + shot("opened");
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host, script);
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_NE(r.out.find("stream R: 9 frames, 320x240"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rig: 3 cameras, 4 table poses"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("preview L: 0."), std::string::npos) << r.out;
  ASSERT_TRUE(studio.has_capture());
  EXPECT_EQ(fs::weakly_canonical(studio.capture()->root), fs::weakly_canonical(out));
  const auto made = tt::capture::read_capture(out);
  ASSERT_EQ(made.frames.size(), cap.frames.size());
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    EXPECT_EQ(made.cameras[c].is_holdout(), cap.cameras[c].is_holdout());
    EXPECT_LT((made.cameras[c].world_to_camera - cap.cameras[c].world_to_camera).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(made.has_masks(static_cast<int>(c))) << made.cameras[c].name;
    for (size_t t = 0; t < cap.frames.size(); ++t) {
      const cv::Mat a = cap.load_image(static_cast<int>(c), static_cast<int>(t));
      const cv::Mat b = made.load_image(static_cast<int>(c), static_cast<int>(t));
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << made.cameras[c].name << " frame " << t;
    }
  }
  // The masks segmented against the clean plates are the synthetic masks but for their outline.
  const cv::Mat m0 = cap.load_mask(0, 1), m1 = made.load_mask(0, 1);
  cv::Mat both, either;
  cv::bitwise_and(m0, m1, both);
  cv::bitwise_or(m0, m1, either);
  EXPECT_GT(static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either), 0.9);
}

TEST(NewCapture, IntrinsicsAreCalibratedInTheWizardFromBoardPictures) {
  TT_REQUIRE_SHARED("opencv_calib/left01.jpg");
  tt::test::TempDir tmp;
  setenv("XDG_CONFIG_HOME", (tmp / "config").c_str(), 1);
  copy_opencv_samples("left", tmp / "board");
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "new_capture\nnew_capture_page calibration\n"
                                      "new_capture_set camera.0.board_images " + (tmp / "board").string() + "\n"
                                      "new_capture_run calibrate_intrinsics 0\nnew_capture_wait 120000\nwait_frames 2\n" +
                                          shot("calibration_board"));
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  const auto at = r.out.find("intrinsics L: rms ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(at + 18)), 0.5) << r.out;
  // A step that fails says why and the wizard stays usable.
  const auto bad = tt::test::run_script(studio, *host,
                                        "new_capture_set camera.1.board_images " + (tmp / "nowhere").string() + "\n"
                                        "new_capture_run calibrate_intrinsics 1\nnew_capture_wait 60000\n");
  EXPECT_TRUE(bad.failed);
  EXPECT_NE(bad.error.find("nowhere: not a folder"), std::string::npos) << bad.error;
}

// The second camera's pose from the first one's, calibrated in the wizard from the OpenCV stereo
// sample's pairs (the first camera's intrinsics calibrated there too, the second's from its own
// pictures): the baseline of `calibrate stereo` on the same pairs, and the rig takes the pose.
TEST(NewCapture, StereoIsCalibratedInTheWizardFromBoardPicturePairs) {
  TT_REQUIRE_SHARED("opencv_calib/right01.jpg");
  tt::test::TempDir tmp;
  setenv("XDG_CONFIG_HOME", (tmp / "config").c_str(), 1);
  for (const char* side : {"left", "right"}) copy_opencv_samples(side, tmp / side);
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "new_capture\nnew_capture_page calibration\n"
                                      "new_capture_set camera.0.board_images " + (tmp / "left").string() + "\n"
                                      "new_capture_run calibrate_intrinsics 0\nnew_capture_wait 120000\n"
                                      "new_capture_set camera.1.stereo_images " + (tmp / "right").string() + "\n"
                                      "new_capture_set camera.1.stereo_first_images " + (tmp / "left").string() + "\n"
                                      "new_capture_run calibrate_stereo 1\nnew_capture_wait 120000\nwait_frames 2\n" +
                                          shot("calibration_stereo"));
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  const auto at = r.out.find("stereo R: rms ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_LT(std::stod(r.out.substr(at + 14)), 1.0) << r.out;
  const auto b = r.out.find("baseline ", at);
  ASSERT_NE(b, std::string::npos) << r.out;
  EXPECT_NEAR(std::stod(r.out.substr(b + 9)), 0.084, 0.005) << r.out;
  // The rig takes the calibrated pose: what is still missing is the table, not R's pose.
  const auto rig = tt::test::run_script(studio, *host, "new_capture_run assemble\nnew_capture_wait 60000\n");
  EXPECT_TRUE(rig.failed);
  EXPECT_NE(rig.error.find("the table:"), std::string::npos) << rig.error;
  // Pictures that do not pair up are refused with both counts.
  fs::remove(tmp / "right" / "right14.jpg");
  const auto bad = tt::test::run_script(studio, *host, "new_capture_run calibrate_stereo 1\nnew_capture_wait 60000\n");
  EXPECT_TRUE(bad.failed);
  EXPECT_NE(bad.error.find("12 pictures of R but 13 of L"), std::string::npos) << bad.error;
}

// A board left on the turning table: "Read the board" finds that R's photos started 2 frames
// early and keeps a frame per 12 degrees of turn, and the capture written has those frames with
// their measured angles.
TEST(NewCapture, TheBoardOnTheTableSynchronisesTheStreamsAndKeepsAFramePerStep) {
  tt::test::TempDir tmp;
  setenv("XDG_CONFIG_HOME", (tmp / "config").c_str(), 1);
  tt::test::write_board_rig(tmp.path(), 50, 2);
  const fs::path out = tmp / "made";
  const std::string script = "new_capture\nnew_capture_set cameras 2\n"
                             "new_capture_set camera.0.name L\nnew_capture_set camera.0.stream " + (tmp / "L").string() + "\n"
                             "new_capture_set camera.1.name R\nnew_capture_set camera.1.stream " + (tmp / "R").string() + "\n"
                             "new_capture_set rig " + (tmp / "rig").string() + "\nnew_capture_set segment false\n"
                             "new_capture_set frames 6\nnew_capture_set every_deg 12\nnew_capture_set sync_by_table true\n"
                             "new_capture_run inspect\nnew_capture_wait 60000\nnew_capture_page frames\n"
                             "new_capture_run table_angles\nnew_capture_wait 120000\n" + shot("frames_by_table") +
                             "new_capture_set out " + out.string() + "\nnew_capture_run write\nnew_capture_wait 120000\n";
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host, script);
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_NE(r.out.find("table: R: offset 2 from the table angles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("table: L: 6 frames by table angle, every 12.0 deg"), std::string::npos) << r.out;
  const auto made = tt::capture::read_capture(out);
  ASSERT_EQ(made.frames.size(), 6u);
  const Eigen::AngleAxisd last(Eigen::Matrix3d(made.frames[5].table_to_world.topLeftCorner<3, 3>()));
  EXPECT_NEAR(last.angle() * 180 / M_PI, 60.0, 1.35);
}
