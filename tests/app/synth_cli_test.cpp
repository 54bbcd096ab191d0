// End-to-end tests of `turntable synth` through the built executable: every body and camera
// layout writes a complete capture, the new options reach capture.json, bad values exit 2.
#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;

using SynthRun = tt::test::CliRun;
SynthRun synth(const std::string& args) { return tt::test::run_cli("synth " + args); }

/// Checks a capture folder: capture.json with `frames` frames and cameras L, R, H of w x h, and
/// an image and a mask of that size for every camera and frame.
void expect_capture(const fs::path& dir, int frames, int w, int h) {
  ASSERT_TRUE(fs::exists(dir / "capture.json")) << dir;
  const nlohmann::json j = tt::read_json(dir / "capture.json");
  ASSERT_EQ(j["frames"].size(), static_cast<size_t>(frames));
  ASSERT_EQ(j["cameras"].size(), 3u);
  for (const auto& cam : j["cameras"]) {
    const std::string name = cam["name"];
    EXPECT_EQ(cam["width"], w);
    EXPECT_EQ(cam["height"], h);
    for (int t = 0; t < frames; ++t) {
      char file[16];
      std::snprintf(file, sizeof file, "%04d.png", t);
      const cv::Mat img = cv::imread((dir / "images" / name / file).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat mask = cv::imread((dir / "masks" / name / file).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(img.empty()) << name << " " << file;
      ASSERT_FALSE(mask.empty()) << name << " " << file;
      EXPECT_EQ(img.cols, w);
      EXPECT_EQ(img.rows, h);
      EXPECT_EQ(mask.cols, w);
      EXPECT_GT(cv::countNonZero(mask), 0) << "an empty mask: " << name << " " << file;
    }
  }
  EXPECT_TRUE(fs::exists(dir / "ground_truth" / "joint_angles.json"));
}

/// Every layout for one subject, small.
void synth_every_layout(const std::string& subject) {
  tt::test::TempDir dir;
  for (const char* layout : {"standard", "ring36"}) {
    const fs::path out = dir / (subject + "_" + layout);
    const SynthRun r = synth("--subject " + subject + " --layout " + layout + " --frames 3 --size 200x150 --quiet --out " +
                             out.string());
    ASSERT_EQ(r.status, 0) << r.out;
    expect_capture(out, 3, 200, 150);
    const auto g = tt::read_json(out / "capture.json")["generator"];
    EXPECT_EQ(g["subject"], subject);
    EXPECT_EQ(g["layout"], layout);
    EXPECT_EQ(g["step_deg"], std::string(layout) == "ring36" ? 10.0 : 12.0);  // the layout's step
  }
}

}  // namespace

TEST(SynthCli, MannequinInEveryLayout) { synth_every_layout("mannequin"); }

TEST(SynthCli, MakeHumanInEveryLayout) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  synth_every_layout("makehuman");
}

TEST(SynthCli, CesiumManInEveryLayout) {
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  synth_every_layout("cesiumman");
}

TEST(SynthCli, TheLayoutSetsFramesStepAndSizeUnlessGiven) {
  tt::test::TempDir dir;
  const SynthRun r = synth("--layout ring36 --frames 1 --motion still --quiet --out " + (dir / "r").string());
  ASSERT_EQ(r.status, 0) << r.out;
  expect_capture(dir / "r", 1, 1024, 768);
  const SynthRun s = synth("--layout ring36 --frames 2 --step 30 --size 120x90 --quiet --out " + (dir / "s").string());
  ASSERT_EQ(s.status, 0) << s.out;
  expect_capture(dir / "s", 2, 120, 90);
  EXPECT_EQ(tt::read_json(dir / "s" / "capture.json")["generator"]["step_deg"], 30.0);
}

TEST(SynthCli, EveryNewOptionReachesCaptureJson) {
  tt::test::TempDir dir;
  const SynthRun r = synth(
      "--arms out --motion plaid --amplitude neck=12,elbow=15 --render realistic --noise realistic --calib-noise 0.5 "
      "--table-noise 0.3 --frames 2 --size 160x120 --quiet --out " +
      (dir / "c").string());
  ASSERT_EQ(r.status, 0) << r.out;
  expect_capture(dir / "c", 2, 160, 120);
  const auto g = tt::read_json(dir / "c" / "capture.json")["generator"];
  EXPECT_EQ(g["arms"], "out");
  EXPECT_EQ(g["render"], "realistic");
  EXPECT_EQ(g["noise"], "realistic");
  EXPECT_EQ(g["amplitude_deg"]["neck"], 12.0);
  EXPECT_EQ(g["amplitude_deg"]["elbow"], 15.0);
  EXPECT_EQ(g["amplitude_deg"]["back"], 8.0);  // plaid's default for the groups not given
  EXPECT_EQ(g["calibration_noise"]["principal_point_px"], 0.25);
  EXPECT_EQ(g["table_noise"]["sigma_deg"], 0.3);
  EXPECT_EQ(g["table_noise"]["angle_error_deg"].size(), 2u);
}

TEST(SynthCli, HelpShowsTheNewFlags) {
  const SynthRun r = synth("--help");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* flag : {"--arms", "--amplitude", "--layout", "--render", "--calib-noise", "--table-noise"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}

TEST(SynthCli, BadValuesExitTwoWithOneClearLine) {
  tt::test::TempDir dir;
  const std::pair<const char*, const char*> cases[] = {
      {"--arms sideways", "--arms"},        {"--amplitude elbow=abc", "--amplitude"},
      {"--amplitude knee=5", "--amplitude"}, {"--layout foo", "--layout"},
      {"--render fancy", "--render"},        {"--table-noise -1", "--table-noise"},
  };
  for (const auto& [args, flag] : cases) {
    const SynthRun r = synth(std::string(args) + " --frames 1 --size 64x48 --quiet --out " + (dir / "x").string());
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(flag), std::string::npos) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / "x" / "capture.json")) << args;
  }
}
