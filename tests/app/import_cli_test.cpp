// `turntable import` end to end: a synthetic capture's frames made into lossless videos (with
// extra frames and one camera started late) or left as photo folders come back as the same
// images and poses; bad input exits 2 with one line naming the file, and writes nothing.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <Eigen/Geometry>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/capture/capture.hpp"
#include "core/util/file_io.hpp"
#include "tests/board_views.hpp"
#include "tests/rig_files.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using tt::test::run_cli;

/// A 4-frame synthetic capture (small, ideal rendering) and its rig: capture.json alone.
fs::path small_capture(const tt::test::TempDir& tmp) {
  const fs::path cap = tmp / "cap";
  const auto r = run_cli("synth --frames 4 --size 160x120 --quiet --out " + cap.string());
  EXPECT_EQ(r.status, 0) << r.out;
  fs::create_directories(tmp / "rig");
  fs::copy_file(cap / "capture.json", tmp / "rig" / "capture.json");
  return cap;
}

void expect_same_capture(const fs::path& a, const fs::path& b) {
  const auto ca = tt::capture::read_capture(a), cb = tt::capture::read_capture(b);
  ASSERT_EQ(ca.cameras.size(), cb.cameras.size());
  ASSERT_EQ(ca.frames.size(), cb.frames.size());
  for (size_t t = 0; t < ca.frames.size(); ++t)
    EXPECT_LT((ca.frames[t].table_to_world - cb.frames[t].table_to_world).cwiseAbs().maxCoeff(), 1e-12);
  for (size_t c = 0; c < ca.cameras.size(); ++c) {
    EXPECT_EQ(ca.cameras[c].name, cb.cameras[c].name);
    EXPECT_LT((ca.cameras[c].K - cb.cameras[c].K).cwiseAbs().maxCoeff(), 1e-9);
    for (size_t t = 0; t < ca.frames.size(); ++t) {
      const cv::Mat ia = ca.load_image(static_cast<int>(c), static_cast<int>(t));
      const cv::Mat ib = cb.load_image(static_cast<int>(c), static_cast<int>(t));
      ASSERT_EQ(ia.size(), ib.size());
      EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0) << ca.cameras[c].name << " frame " << t;
    }
  }
}

}  // namespace

TEST(ImportCli, VideosOfACaptureImportBackToTheSameImages) {
  tt::test::TempDir tmp;
  const fs::path cap_dir = small_capture(tmp);
  const auto cap = tt::capture::read_capture(cap_dir);
  std::string args = "import --rig " + (tmp / "rig").string() + " --every 2 --offset R=1 --json --quiet";
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    const std::string name = cap.cameras[c].name;
    const fs::path file = tmp / (name + ".avi");
    tt::test::write_stream_video(cap, static_cast<int>(c), name == "R" ? 1 : 0, file);  // R started one frame late
    args += " --video " + name + "=" + file.string();
  }
  const auto r = run_cli(args + " --out " + (tmp / "back").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 4);
  expect_same_capture(cap_dir, tmp / "back");
  EXPECT_FALSE(fs::exists(tmp / "back.partial"));
}

TEST(ImportCli, PhotoFoldersImportWithAConstantStep) {
  tt::test::TempDir tmp;
  const fs::path cap_dir = small_capture(tmp);
  std::string args = "import --rig " + (tmp / "rig" / "capture.json").string() + " --quiet";
  for (const char* c : {"L", "R", "H"}) args += std::string(" --photos ") + c + "=" + (cap_dir / "images" / c).string();
  ASSERT_EQ(run_cli(args + " --out " + (tmp / "back").string()).status, 0);
  expect_same_capture(cap_dir, tmp / "back");
  // The same photos with a constant step instead of the rig's poses: frame t turned t x 12 degrees.
  const auto s = run_cli(args + " --step-deg 12 --out " + (tmp / "stepped").string());
  ASSERT_EQ(s.status, 0) << s.out;
  const auto back = tt::capture::read_capture(tmp / "stepped");
  EXPECT_NEAR(back.frames[3].table_to_world(0, 0), std::cos(36.0 * M_PI / 180.0), 1e-12);
}

// A board lying on the table while the table turns unevenly: --every-deg keeps a frame per 12
// degrees of turn that L's stream shows (the measured angles become the table poses), and
// --sync-by-table finds that R's stream started 2 frames early.
TEST(ImportCli, FramesKeptByTheTableAngleAndStreamsSynchronisedByIt) {
  tt::test::TempDir tmp;
  tt::test::write_board_rig(tmp.path(), 50, 2);
  const std::string streams = " --rig " + (tmp / "rig").string() + " --photos L=" + (tmp / "L").string() + " --photos R=" +
                              (tmp / "R").string();
  const auto r = run_cli("import" + streams + " --every-deg 12 --frames 6 --sync-by-table --json --quiet --out " +
                         (tmp / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const auto angles = j.at("table_angles_deg").get<std::vector<double>>();
  ASSERT_EQ(angles.size(), 6u);
  EXPECT_NE(j.at("notes").dump().find("R: offset 2 from the table angles"), std::string::npos) << j.dump(2);
  const auto back = tt::capture::read_capture(tmp / "out");
  ASSERT_EQ(back.frames.size(), 6u);
  for (size_t t = 0; t < angles.size(); ++t) {
    EXPECT_NEAR(angles[t], 12.0 * static_cast<double>(t), 1.35) << t;  // half the largest step, and noise
    const Eigen::AngleAxisd turn(Eigen::Matrix3d(back.frames[t].table_to_world.topLeftCorner<3, 3>()));
    EXPECT_NEAR(turn.angle() * 180 / M_PI, std::abs(angles[t]), 1e-6) << t;
  }
  // R's image of the last kept frame is its photo two frames on from L's.
  const cv::Mat l_img = back.load_image(0, 5), r_img = back.load_image(1, 5);
  bool found = false;
  for (const auto& e : fs::directory_iterator(tmp / "L")) {
    const cv::Mat photo = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    if (cv::norm(photo, l_img, cv::NORM_INF) > 0) continue;
    const int lk = std::stoi(e.path().stem().string());
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", lk + 2);
    EXPECT_EQ(cv::norm(cv::imread((tmp / "R" / name).string(), cv::IMREAD_COLOR), r_img, cv::NORM_INF), 0) << lk;
    found = true;
  }
  EXPECT_TRUE(found);
  // An angle camera without a stream: one line naming it, exit 2, nothing written.
  const auto bad = run_cli("import" + streams + " --every-deg 12 --angle-camera Q --quiet --out " + (tmp / "bad").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--angle-camera Q: no stream for that camera"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(tmp / "bad"));
}

TEST(ImportCli, BadStreamsAndSetsExitTwoNamingTheFileAndWriteNothing) {
  tt::test::TempDir tmp;
  const fs::path cap_dir = small_capture(tmp);
  const std::string rig = " --rig " + (tmp / "rig").string() + " --quiet --out " + (tmp / "out").string();
  const auto expect_refused = [&](const std::string& args, const std::string& says) {
    const auto r = run_cli("import " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(tmp / "out")) << args;
    EXPECT_FALSE(fs::exists(tmp / "out.partial")) << args;
  };
  std::ofstream(tmp / "broken.mp4") << "not a video";
  const std::string photos = " --photos R=" + (cap_dir / "images/R").string() + " --photos H=" + (cap_dir / "images/H").string();
  expect_refused("--video L=" + (tmp / "broken.mp4").string() + photos + rig, "broken.mp4: cannot be opened as a video");
  // Camera L with one photo fewer than R and H.
  fs::create_directories(tmp / "L3");
  for (int t = 0; t < 3; ++t) {
    char f[16];
    std::snprintf(f, sizeof f, "%04d.png", t);
    fs::copy_file(cap_dir / "images/L" / f, tmp / "L3" / f);
  }
  expect_refused("--photos L=" + (tmp / "L3").string() + photos + rig, "L3: 4 frames wanted, the stream holds 3 (the rig has 4 turntable poses)");
  expect_refused("--photos L=" + (cap_dir / "images/L").string() + " --photos R=" + (tmp / "L3").string() +
                     " --photos H=" + (cap_dir / "images/H").string() + " --frames 3 --step-deg 12" + rig,
                 "different frame counts");
  expect_refused("--photos L=" + (cap_dir / "images/L").string() + " --photos H=" + (cap_dir / "images/H").string() + rig,
                 "camera R of the rig has no stream");
  // Published sets: a P of rank < 3, a par line with 20 numbers.
  std::ofstream(tmp / "P.txt") << "0000.png\n1 0 0 0\n0 1 0 0\n2 0 0 0\n";
  expect_refused("--pmatrices " + (tmp / "P.txt").string() + " --images " + (cap_dir / "images/L").string() + " --out " +
                     (tmp / "out").string(),
                 "P.txt:4: the projection matrix has rank < 3");
  std::string par = "1\n0000.png";
  for (int i = 0; i < 20; ++i) par += " 1";
  std::ofstream(tmp / "set_par.txt") << par << "\n";
  expect_refused("--middlebury " + (tmp / "set_par.txt").string() + " --images " + (cap_dir / "images/L").string() +
                     " --out " + (tmp / "out").string(),
                 "set_par.txt:2: expected a name and 21 numbers");
}

TEST(ImportCli, ARigFromCalibrationFilesPlacesEveryCameraAndTakesItsStreams) {
  tt::test::TempDir tmp;
  const fs::path cap_dir = small_capture(tmp);
  const auto cap = tt::capture::read_capture(cap_dir);
  // The calibration files a real rig would have: intrinsics per camera, stereo poses from L,
  // and L's turntable calibration.
  ASSERT_EQ(cap.cameras[0].name, "L");
  const auto files = tt::test::write_rig_files(cap, tmp.path());
  std::string args = "calibrate rig --turntable " + files.turntable.string() + " --holdout H --out " + (tmp / "rig2").string();
  for (const auto& c : cap.cameras) args += " --camera " + c.name + "=" + files.intrinsics.at(c.name).string();
  for (const auto& [name, file] : files.stereo) args += " --stereo " + name + "=" + file.string();
  const auto r = run_cli(args);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rig = tt::capture::read_capture(tmp / "rig2");
  ASSERT_EQ(rig.cameras.size(), cap.cameras.size());
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    EXPECT_LT((rig.cameras[c].world_to_camera - cap.cameras[c].world_to_camera).cwiseAbs().maxCoeff(), 1e-9) << cap.cameras[c].name;
    EXPECT_EQ(rig.cameras[c].is_holdout(), cap.cameras[c].is_holdout());
  }
  std::string imp = "import --rig " + (tmp / "rig2").string() + " --quiet --out " + (tmp / "back").string();
  for (const char* c : {"L", "R", "H"}) imp += std::string(" --photos ") + c + "=" + (cap_dir / "images" / c).string();
  ASSERT_EQ(run_cli(imp).status, 0);
  expect_same_capture(cap_dir, tmp / "back");
  // A camera without its pose from L is refused.
  const auto bad = run_cli("calibrate rig --camera L=" + files.intrinsics.at("L").string() + " --camera R=" +
                           files.intrinsics.at("R").string() + " --turntable " + files.turntable.string() + " --out " +
                           (tmp / "rig3").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("camera R has no pose"), std::string::npos) << bad.out;
}
