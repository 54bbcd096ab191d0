#include <cmath>
#include <fstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

using namespace tt::capture;
using tt::test::TempDir;

namespace {

Capture small_capture(const fs::path& root, int frames = 3) {
  Capture cap;
  cap.root = root;
  for (int i = 0; i < 2; ++i) {
    Camera c;
    c.name = i == 0 ? "L" : "H";
    c.role = i == 0 ? CameraRole::kReconstruct : CameraRole::kHoldout;
    c.width = 64;
    c.height = 48;
    c.K << 60, 0, 31.5, 0, 60, 23.5, 0, 0, 1;
    if (i == 1) c.distortion = {0.01, -0.002, 0.0005, 0.0001, 0.0};
    Eigen::Matrix4d w2c = Eigen::Matrix4d::Identity();
    w2c.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    w2c(2, 3) = 3.0;
    c.world_to_camera = w2c;
    cap.cameras.push_back(c);
  }
  for (int t = 0; t < frames; ++t) {
    Frame f;
    f.index = t;
    f.table_to_world.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(t * 12.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    cap.frames.push_back(f);
  }
  return cap;
}

void write_all(const Capture& cap) {
  write_capture_json(cap);
  for (int c = 0; c < 2; ++c)
    for (int t = 0; t < static_cast<int>(cap.frames.size()); ++t) {
      write_image(cap, c, t, cv::Mat(48, 64, CV_8UC3, cv::Scalar(200, 100, 50)));
      cv::Mat m = cv::Mat::zeros(48, 64, CV_8UC1);
      cv::rectangle(m, cv::Rect(20, 10, 20, 30), cv::Scalar(255), cv::FILLED);
      write_mask(cap, c, t, m);
    }
}

std::string error_of(const fs::path& root) {
  try {
    const Capture c = read_capture(root);
    validate_images(c);
  } catch (const tt::InputError& e) {
    return e.what();
  }
  return "";
}

nlohmann::json manifest(const fs::path& root) { return tt::read_json(root / "capture.json"); }
void put(const fs::path& root, const nlohmann::json& j) { tt::write_json_atomic(root / "capture.json", j); }

}  // namespace

TEST(Capture, RoundTrip) {
  TempDir d;
  const Capture a = small_capture(d.path());
  write_all(a);
  const Capture b = read_capture(d.path());
  validate_images(b);
  ASSERT_EQ(b.cameras.size(), 2u);
  ASSERT_EQ(b.frames.size(), 3u);
  for (int c = 0; c < 2; ++c) {
    EXPECT_EQ(b.cameras[c].name, a.cameras[c].name);
    EXPECT_EQ(b.cameras[c].role, a.cameras[c].role);
    EXPECT_EQ(b.cameras[c].width, 64);
    EXPECT_TRUE(b.cameras[c].K.isApprox(a.cameras[c].K));
    EXPECT_EQ(b.cameras[c].distortion, a.cameras[c].distortion);
    EXPECT_TRUE(b.cameras[c].world_to_camera.isApprox(a.cameras[c].world_to_camera, 1e-12));
    EXPECT_TRUE(b.has_masks(c));
  }
  for (int t = 0; t < 3; ++t) EXPECT_TRUE(b.frames[t].table_to_world.isApprox(a.frames[t].table_to_world, 1e-12));
  EXPECT_EQ(b.holdout_cameras(), std::vector<int>{1});
  EXPECT_EQ(b.reconstruct_cameras(), std::vector<int>{0});
  const cv::Mat m = b.load_mask(0, 1);
  EXPECT_EQ(cv::countNonZero(m), 20 * 30);
  const TurntableMotion mo = estimate_turntable_motion(b);
  EXPECT_NEAR(mo.step_deg, 12.0, 1e-9);
  EXPECT_NEAR(mo.axis_world.z(), 1.0, 1e-9);
}

TEST(Capture, HandWrittenManifestWithDefaults) {
  TempDir d;
  std::ofstream(d / "capture.json") << R"({
    "format": "turntable-capture", "version": 1,
    "cameras": [ { "name": "cam_1", "width": 8, "height": 6,
                   "K": [[10, 0, 4], [0, 10, 3], [0, 0, 1]],
                   "world_to_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,2],[0,0,0,1]] } ],
    "frames": [ { "index": 0, "table_to_world": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]] } ],
    "rig": "unknown keys are ignored" })";
  fs::create_directories(d / "images/cam_1");
  cv::imwrite((d / "images/cam_1/0000.jpg").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  const Capture c = read_capture(d.path());
  EXPECT_NO_THROW(validate_images(c));
  EXPECT_EQ(c.cameras[0].role, CameraRole::kReconstruct);
  EXPECT_TRUE(c.cameras[0].distortion.empty());
  EXPECT_FALSE(c.has_masks(0));
  EXPECT_EQ(c.extra["rig"], "unknown keys are ignored");
}

TEST(CaptureBadInput, MalformedJson) {
  TempDir d;
  std::ofstream(d / "capture.json") << "{ \"cameras\": [ ";
  EXPECT_NE(error_of(d.path()).find("malformed JSON"), std::string::npos);
}

TEST(CaptureBadInput, MissingKey) {
  TempDir d;
  write_all(small_capture(d.path()));
  auto j = manifest(d.path());
  j["cameras"][0].erase("K");
  put(d.path(), j);
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("camera L"), std::string::npos) << e;
  EXPECT_NE(e.find("missing key \"K\""), std::string::npos) << e;
}

TEST(CaptureBadInput, NonOrthonormalRotation) {
  TempDir d;
  write_all(small_capture(d.path()));
  auto j = manifest(d.path());
  j["frames"][1]["table_to_world"][0][0] = 1.5;
  put(d.path(), j);
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("frames[1].table_to_world"), std::string::npos) << e;
  EXPECT_NE(e.find("orthonormal"), std::string::npos) << e;
}

TEST(CaptureBadInput, NonFiniteNumber) {
  TempDir d;
  write_all(small_capture(d.path()));
  // JSON has no infinity; a number too large for a double parses as one.
  std::string text = tt::read_file(d / "capture.json");
  const auto k = text.find("\"K\"");
  const auto num = text.find_first_of("0123456789", k);
  text.replace(num, text.find_first_of(",]", num) - num, "1e999");
  tt::write_file_atomic(d / "capture.json", text);
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("non-finite"), std::string::npos) << e;
  EXPECT_NE(e.find("key \"K\""), std::string::npos) << e;
  EXPECT_NE(e.find("capture.json: line"), std::string::npos) << e;
}

TEST(CaptureBadInput, MissingImage) {
  TempDir d;
  write_all(small_capture(d.path()));
  fs::remove(d / "images/H/0002.png");
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("images/H/0002.png"), std::string::npos) << e;
  EXPECT_NE(e.find("frame 2"), std::string::npos) << e;
}

TEST(CaptureBadInput, UnreadableImage) {
  TempDir d;
  write_all(small_capture(d.path()));
  std::ofstream(d / "images/L/0001.png") << "not a png";
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("images/L/0001.png"), std::string::npos) << e;
  EXPECT_NE(e.find("unreadable"), std::string::npos) << e;
}

TEST(CaptureBadInput, ImageSizeDiffers) {
  TempDir d;
  const Capture c = small_capture(d.path());
  write_all(c);
  write_image(c, 0, 1, cv::Mat(40, 64, CV_8UC3, cv::Scalar(0)));
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("images/L/0001.png"), std::string::npos) << e;
  EXPECT_NE(e.find("64x40"), std::string::npos) << e;
}

TEST(CaptureBadInput, NonContiguousFrames) {
  TempDir d;
  write_all(small_capture(d.path()));
  auto j = manifest(d.path());
  j["frames"][2]["index"] = 5;
  put(d.path(), j);
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("frames[2].index"), std::string::npos) << e;
  EXPECT_NE(e.find("without gaps"), std::string::npos) << e;
}

TEST(CaptureBadInput, MaskNot8Bit) {
  TempDir d;
  write_all(small_capture(d.path()));
  cv::imwrite((d / "masks/L/0000.png").string(), cv::Mat(48, 64, CV_16UC1, cv::Scalar(65535)));
  const std::string e = error_of(d.path());
  EXPECT_NE(e.find("masks/L/0000.png"), std::string::npos) << e;
  EXPECT_NE(e.find("not 8-bit"), std::string::npos) << e;
}

TEST(Projection, MatchesOpenCvProjectPoints) {
  TempDir d;
  const Capture cap = small_capture(d.path());
  const Camera& cam = cap.cameras[1];
  const Eigen::Matrix4d M = cap.camera_from_table(1, 2);
  const Projector pr(cam, M);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 20; ++i) pts.emplace_back(0.1 * (i % 5) - 0.2, 0.05 * i - 0.5, 0.03 * i);
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F), K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    t.at<double>(r) = M(r, 3);
    for (int c = 0; c < 3; ++c) {
      R.at<double>(r, c) = M(r, c);
      K.at<double>(r, c) = cam.K(r, c);
    }
  }
  cv::Mat rvec;
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2d> out;
  cv::projectPoints(pts, rvec, t, K, cam.distortion, out);
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(pr.project(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z), uv));
    EXPECT_NEAR(uv.x(), out[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), out[i].y, 1e-6);
  }
  const Eigen::Vector2d xn(0.2, -0.1);
  EXPECT_LT((undistort_normalized(cam.distortion, distort_normalized(cam.distortion, xn)) - xn).norm(), 1e-10);
}
