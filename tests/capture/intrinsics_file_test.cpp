// A capture camera's intrinsics named as an OpenCV file instead of written inline.
#include <fstream>

#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/capture/intrinsics_file.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"

using namespace tt::capture;
using tt::test::TempDir;

namespace {
const char* kYaml = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 536.1, 0., 342.4, 0., 536.0, 235.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.265, -0.047, 0.0018, -0.0003, 0.252 ]
)";

void write_manifest(const TempDir& d, const std::string& camera_keys) {
  std::ofstream(d / "capture.json") << R"({ "cameras": [ { "name": "L", )" << camera_keys << R"(,
      "world_to_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,2],[0,0,0,1]] } ],
    "frames": [ { "index": 0, "table_to_world": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]] } ] })";
}
}  // namespace

TEST(IntrinsicsFile, ACaptureCameraReadsItsFile) {
  TempDir d;
  std::filesystem::create_directories(d / "calib");
  std::ofstream(d / "calib/L.yml") << kYaml;
  write_manifest(d, R"("intrinsics": "calib/L.yml")");
  const Capture c = read_capture(d.path());
  const Camera& cam = c.cameras[0];
  EXPECT_EQ(cam.width, 640);
  EXPECT_EQ(cam.height, 480);
  EXPECT_DOUBLE_EQ(cam.K(0, 0), 536.1);
  EXPECT_DOUBLE_EQ(cam.K(1, 2), 235.5);
  ASSERT_EQ(cam.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(cam.distortion[4], 0.252);
}

TEST(IntrinsicsFile, MissingOrMalformedFilesAreNamed) {
  TempDir d;
  write_manifest(d, R"("intrinsics": "calib/none.yml")");
  try {
    read_capture(d.path());
    FAIL();
  } catch (const tt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("none.yml"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(d / "calib");
  std::ofstream(d / "calib/none.yml") << "%YAML:1.0\n---\nimage_width: 640\n";
  try {
    read_capture(d.path());
    FAIL();
  } catch (const tt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no \"camera_matrix\" matrix"), std::string::npos) << e.what();
  }
}

// Brackets that do not balance are refused before OpenCV's YAML parser sees them (it ran for
// minutes on such fuzz findings); brackets in quoted strings, in comments or inside a plain
// scalar after a quote character do not count.
TEST(IntrinsicsFile, UnbalancedBracketsAreRefusedBeforeOpenCvParses) {
  TempDir d;
  std::filesystem::create_directories(d / "calib");
  write_manifest(d, R"("intrinsics": "calib/L.yml")");
  std::ofstream(d / "calib/L.yml") << kYaml << "note: \"a [ in a string {\"\n# a comment ] }\nowner: O'Brien [lab\n"
                                   << "tag: 'single [ quoted'\nlist: [1, [2, 3], {a: 4}]\n";
  const Capture c = read_capture(d.path());
  EXPECT_DOUBLE_EQ(c.cameras[0].K(0, 0), 536.1);
  const auto refused = [&](const std::string& tail, const std::string& says) {
    std::ofstream(d / "calib/L.yml") << kYaml << tail;
    try {
      read_capture(d.path());
      ADD_FAILURE() << "read: " << tail;
    } catch (const tt::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("bad: {rows: 1, data: [0.1, 0]}}\n", "L.yml:15: '}' closes nothing");
  refused("bad: [[[[rows: 3\n", "a '[' is never closed");
  refused("bad: [1, 2}\n", "'}' closes nothing");
}
