// The generator end to end on small captures: the folder follows CAPTURE_FORMAT.md, the masks
// are the ground-truth meshes seen through the capture's own cameras, same seed same bytes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stop_token>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/synth.hpp"
#include "core/util/file_io.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

class SmallCapture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const auto o = test::small_options(5, 240, 180, synth::MotionKind::kWobble);
    result_ = synth::generate(o, test::test_subject(), dir_->path() / "cap", JobContext{});
    std::printf("small capture: %d frames x %d cameras %dx%d in %.2f s\n", result_.frames, result_.cameras, o.width,
                o.height, result_.seconds);
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path folder() { return dir_->path() / "cap"; }
  static test::TempDir* dir_;
  static synth::SynthResult result_;
};
test::TempDir* SmallCapture::dir_ = nullptr;
synth::SynthResult SmallCapture::result_;

}  // namespace

TEST_F(SmallCapture, FollowsTheCaptureFormat) {
  const auto cap = capture::read_capture(folder());
  capture::validate_images(cap);
  ASSERT_EQ(cap.cameras.size(), 3u);
  ASSERT_EQ(cap.frames.size(), 5u);
  EXPECT_EQ(cap.cameras[0].name, "L");
  EXPECT_EQ(cap.cameras[1].name, "R");
  EXPECT_EQ(cap.cameras[2].name, "H");
  EXPECT_FALSE(cap.cameras[0].is_holdout());
  EXPECT_FALSE(cap.cameras[1].is_holdout());
  EXPECT_TRUE(cap.cameras[2].is_holdout());
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(cap.has_masks(c));
  EXPECT_TRUE(cap.has_ground_truth());
  const auto motion = capture::estimate_turntable_motion(cap);
  EXPECT_TRUE(motion.valid);
  EXPECT_NEAR(motion.step_deg, 12.0, 1e-6);
  EXPECT_NEAR(std::abs(motion.axis_world.z()), 1.0, 1e-9);
  // Camera geometry: L about 1 m up and 3 m out, R looking down about 40°, 90° from L.
  const Eigen::Vector3d l = cap.cameras[0].center_world(), r = cap.cameras[1].center_world(),
                        h = cap.cameras[2].center_world();
  EXPECT_NEAR(l.z(), 1.0, 1e-6);
  EXPECT_NEAR(l.head<2>().norm(), 3.0, 1e-6);
  const Eigen::Vector3d r_axis = cap.cameras[1].world_to_camera.block<1, 3>(2, 0).transpose();
  EXPECT_NEAR(std::asin(-r_axis.z()) * 180 / M_PI, 40.0, 0.5);
  const double az = std::atan2(r.y(), r.x()) - std::atan2(l.y(), l.x());
  EXPECT_NEAR(std::remainder(az, 2 * M_PI) * 180 / M_PI, 90.0, 1e-6);
  EXPECT_GT(h.z(), l.z() + 0.3);
  // Ground truth next to it.
  for (const char* f : {"rest.ply", "mesh_0000.ply", "mesh_0004.ply", "joint_angles.json", "cameras.json"})
    EXPECT_TRUE(fs::exists(folder() / "ground_truth" / f)) << f;
  EXPECT_FALSE(fs::exists(folder() / ".synth-incomplete"));
  const auto ja = read_json(folder() / "ground_truth" / "joint_angles.json");
  EXPECT_EQ(ja["frames"].size(), 5u);
  const auto sk = body::skeleton_from_json(ja["skeleton"], "joint_angles.json");
  EXPECT_EQ(sk.bone_count(), test::test_subject().model.skeleton.bone_count());
}

TEST_F(SmallCapture, MasksAreTheGroundTruthMeshesSeenThroughTheCaptureCameras) {
  const auto cap = capture::read_capture(folder());
  const double worst = test::worst_reprojection_iou(cap);
  std::printf("worst re-projection IoU (wobble, no noise): %.5f\n", worst);
  EXPECT_GT(worst, 0.995);
}

TEST_F(SmallCapture, WholeBodyInEveryImageAndVerticesProjectIntoTheMasks) {
  // An independent check without GL: project the ground-truth vertices with the capture's
  // matrices (CAPTURE_FORMAT.md's equation) and look them up in the masks.
  const auto cap = capture::read_capture(folder());
  for (size_t t = 0; t < cap.frames.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "mesh_%04zu.ply", t);
    const geometry::Mesh gt = geometry::read_ply(folder() / "ground_truth" / name);
    for (int c = 0; c < 3; ++c) {
      const capture::Projector P(cap.cameras[c], cap.camera_from_table(c, static_cast<int>(t)));
      cv::Mat mask = cap.load_mask(c, static_cast<int>(t)), grown;
      cv::dilate(mask, grown, cv::Mat::ones(3, 3, CV_8U));
      int inside = 0;
      for (const auto& v : gt.vertices) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(P.project(v.cast<double>(), uv));
        ASSERT_GE(uv.x(), 1.0) << "camera " << c << " frame " << t;
        ASSERT_GE(uv.y(), 1.0);
        ASSERT_LE(uv.x(), cap.cameras[c].width - 2.0);
        ASSERT_LE(uv.y(), cap.cameras[c].height - 2.0);
        inside += grown.at<uchar>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x()))) > 0;
      }
      EXPECT_GT(inside, 0.999 * gt.vertices.size()) << "camera " << c << " frame " << t;
      // No part of the subject touches the image border.
      EXPECT_EQ(cv::countNonZero(mask.row(0)) + cv::countNonZero(mask.row(mask.rows - 1)) +
                    cv::countNonZero(mask.col(0)) + cv::countNonZero(mask.col(mask.cols - 1)),
                0);
    }
  }
}

TEST_F(SmallCapture, ColourImagesShowTheSubjectOnTheBlueBackdrop) {
  const auto cap = capture::read_capture(folder());
  for (int c = 0; c < 3; ++c) {
    const cv::Mat img = cap.load_image(c, 0);
    cv::Mat mask;  // without the antialiased rim, where the backdrop blends in
    cv::erode(cap.load_mask(c, 0), mask, cv::Mat::ones(3, 3, CV_8U));
    const cv::Vec3b corner = img.at<cv::Vec3b>(0, 0);
    EXPECT_EQ(corner, cv::Vec3b(synth::kBackdropRgb[2], synth::kBackdropRgb[1], synth::kBackdropRgb[0]));
    // Subject pixels are not backdrop-coloured and not flat.
    cv::Scalar mean, sd;
    cv::meanStdDev(img, mean, sd, mask);
    EXPECT_GT(sd[0] + sd[1] + sd[2], 45.0) << "camera " << c;
    int bluish = 0, n = 0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        if (mask.at<uchar>(y, x)) {
          const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
          bluish += p[0] > p[2] + 40 && p[0] > p[1] + 40;
          ++n;
        }
    EXPECT_LT(bluish, n / 100) << "camera " << c;
  }
}

namespace {
/// A contact sheet: for each chosen frame a row of colour images then a row of masks, all cameras.
cv::Mat contact_sheet(const capture::Capture& cap, const std::vector<int>& frames) {
  std::vector<cv::Mat> rows;
  for (int t : frames) {
    std::vector<cv::Mat> colour, masks;
    for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c) {
      cv::Mat img = cap.load_image(c, t).clone(), m;
      cv::putText(img, cap.cameras[c].name + " t=" + std::to_string(t), {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(255, 255, 255), 1);
      cv::cvtColor(cap.load_mask(c, t), m, cv::COLOR_GRAY2BGR);
      colour.push_back(img);
      masks.push_back(m);
    }
    cv::Mat a, b;
    cv::hconcat(colour, a);
    cv::hconcat(masks, b);
    rows.push_back(a);
    rows.push_back(b);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  return sheet;
}
}  // namespace

TEST(SynthContactSheet, DefaultMannequinWobbleAllCameras) {
  test::TempDir dir;
  auto o = test::small_options(30, 400, 300, synth::MotionKind::kWobble, 3);
  const auto r = synth::generate(o, synth::mannequin(), dir / "cap", JobContext{});
  std::printf("default mannequin: %d vertices, %d triangles; 30 frames 400x300 in %.2f s\n", r.vertices, r.triangles,
              r.seconds);
  const auto cap = capture::read_capture(dir / "cap");
  const cv::Mat sheet = contact_sheet(cap, {0, 10, 20});
  const fs::path out = test::output_dir() / "synth_contact_sheet.png";
  cv::imwrite(out.string(), sheet);
  std::printf("contact sheet: %s\n", out.c_str());
  const double worst = test::worst_reprojection_iou(cap);
  std::printf("worst re-projection IoU (default mannequin, wobble, 30 frames): %.5f\n", worst);
  EXPECT_GT(worst, 0.995);
}

TEST(SynthGenerate, SameSeedSameBytesDifferentSeedDifferentMotion) {
  test::TempDir dir;
  const auto& subj = test::test_subject();
  const auto o = test::small_options(3, 160, 120, synth::MotionKind::kWobble, 11);
  synth::generate(o, subj, dir / "a", JobContext{});
  synth::generate(o, subj, dir / "b", JobContext{});
  auto o2 = o;
  o2.seed = 12;
  synth::generate(o2, subj, dir / "c", JobContext{});
  const auto a = test::read_tree(dir / "a"), b = test::read_tree(dir / "b"), c = test::read_tree(dir / "c");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between two runs with the same seed";
  }
  EXPECT_NE(a.at("ground_truth/joint_angles.json"), c.at("ground_truth/joint_angles.json"));
  EXPECT_NE(a.at("ground_truth/mesh_0001.ply"), c.at("ground_truth/mesh_0001.ply"));
  EXPECT_NE(a.at("masks/L/0001.png"), c.at("masks/L/0001.png"));
}

TEST(SynthGenerate, MotionsMoveTheUpperBodyWithinAmplitudeAndLimitsFeetPlanted) {
  const auto& subj = synth::mannequin();
  const auto& sk = subj.model.skeleton;
  const auto roles = synth::bone_roles(sk);
  for (auto kind : {synth::MotionKind::kStill, synth::MotionKind::kWobble, synth::MotionKind::kPlaid}) {
    synth::MotionSpec spec;
    spec.kind = kind;
    const auto poses = synth::make_motion(subj, spec, 30, 5);
    const double gain = kind == synth::MotionKind::kPlaid ? 2.0 : kind == synth::MotionKind::kWobble ? 1.0 : 0.0;
    double biggest_arm = 0;
    for (const auto& th : poses) {
      ASSERT_TRUE(sk.clamp(th).isApprox(th, 1e-12)) << "a pose outside the joint limits";
      for (int b = 0; b < sk.bone_count(); ++b) {
        const double amp = gain * synth::wobble_amplitude_deg(roles[b].role);
        for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
          const int i = sk.dof_offset(b) + static_cast<int>(k);
          const double d = std::abs(th[i] - subj.base_pose[i]);
          EXPECT_LE(d, amp + 1e-9) << sk.bones[b].name << " " << sk.bones[b].dofs[k].name();
          if (roles[b].role == synth::BoneRole::kHumerus) biggest_arm = std::max(biggest_arm, d);
        }
      }
    }
    if (gain > 0) {
      EXPECT_GT(biggest_arm, 0.5 * 10.0 * gain) << "the arms hardly move";
    }
    // Feet planted: the posed feet are where the base pose has them.
    const auto M0 = body::forward_kinematics(sk, subj.base_pose);
    for (const auto& th : poses) {
      const auto M = body::forward_kinematics(sk, th);
      for (const char* f : {"foot_l", "foot_r"}) {
        const int b = sk.bone_index(f);
        EXPECT_TRUE(M[b].isApprox(M0[b], 1e-12)) << f;
      }
    }
  }
}

TEST(SynthGenerate, RealisticNoisePerturbsMasksAndCalibrationButImagesKeepTrueCameras) {
  test::TempDir dir;
  auto o = test::small_options(3, 400, 300, synth::MotionKind::kWobble, 5);
  o.noise = synth::NoiseKind::kRealistic;
  synth::generate(o, test::test_subject(), dir / "n", JobContext{});
  auto clean = o;
  clean.noise = synth::NoiseKind::kNone;
  synth::generate(clean, test::test_subject(), dir / "c", JobContext{});
  const auto cap = capture::read_capture(dir / "n");
  capture::validate_images(cap);
  // The true cameras are in ground_truth/cameras.json; capture.json's are off by 0.5 px / 0.2°.
  capture::Capture truth = cap;
  {
    nlohmann::json j = capture::capture_to_json(cap);
    j["cameras"] = read_json(dir / "n" / "ground_truth" / "cameras.json")["cameras"];
    write_json_atomic(dir / "truth" / "capture.json", j);
    truth.cameras = capture::read_capture(dir / "truth").cameras;
  }
  for (size_t c = 0; c < cap.cameras.size(); ++c) {
    const double pp = (cap.cameras[c].K.col(2) - truth.cameras[c].K.col(2)).norm();
    const Eigen::Matrix3d dR = cap.cameras[c].world_to_camera.topLeftCorner<3, 3>() *
                               truth.cameras[c].world_to_camera.topLeftCorner<3, 3>().transpose();
    const double rot_deg = std::acos(std::clamp((dR.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
    EXPECT_NEAR(pp, 0.5, 1e-9);
    EXPECT_NEAR(rot_deg, 0.2, 1e-6);
    EXPECT_NEAR((cap.cameras[c].center_world() - truth.cameras[c].center_world()).norm(), 0.0, 1e-9);
  }
  const auto clean_cap = capture::read_capture(dir / "c");
  const double iou_true = test::worst_reprojection_iou(cap, &truth.cameras);
  const double iou_clean = test::worst_reprojection_iou(clean_cap);
  std::printf("noisy masks vs ground truth through the true cameras: worst IoU %.4f (clean %.5f)\n", iou_true, iou_clean);
  EXPECT_GT(iou_true, 0.80);  // limbs are a few pixels wide at this size
  EXPECT_LT(iou_true, 0.995);
  EXPECT_GT(iou_clean, 0.995);
  // Boundary noise of 1-2 px: the noisy mask's boundary lies within 2.5 px of the clean one.
  for (int c = 0; c < 3; ++c) {
    const cv::Mat n = cap.load_mask(c, 1), m = clean_cap.load_mask(c, 1);
    cv::Mat diff = n != m;
    const double changed = cv::countNonZero(diff);
    cv::Mat edge;
    cv::morphologyEx(m, edge, cv::MORPH_GRADIENT, cv::Mat::ones(3, 3, CV_8U));
    std::printf("camera %d: %.0f mask pixels changed, boundary length ~%d px\n", c, changed, cv::countNonZero(edge) / 2);
    EXPECT_GT(changed, 0.3 * cv::countNonZero(edge) / 2);  // on the order of a pixel along the boundary
    // Colour noise: images differ from the clean rendering but only slightly on average.
    cv::Mat d;
    cv::absdiff(cap.load_image(c, 1), clean_cap.load_image(c, 1), d);
    const double mean_diff = cv::mean(d)[0];
    EXPECT_GT(mean_diff, 0.5);
    EXPECT_LT(mean_diff, 12.0);
  }
}

TEST(SynthGenerate, RefusesForeignFoldersRewritesItsOwnAndLeavesNoCaptureWhenStopped) {
  test::TempDir dir;
  const auto o = test::small_options(2, 96, 72, synth::MotionKind::kStill);
  fs::create_directories(dir / "foreign");
  write_file_atomic(dir / "foreign" / "notes.txt", "precious");
  EXPECT_THROW(synth::generate(o, test::test_subject(), dir / "foreign", JobContext{}), InputError);
  EXPECT_TRUE(fs::exists(dir / "foreign" / "notes.txt"));
  synth::generate(o, test::test_subject(), dir / "own", JobContext{});
  auto o3 = o;
  o3.frames = 1;
  synth::generate(o3, test::test_subject(), dir / "own", JobContext{});
  EXPECT_EQ(capture::read_capture(dir / "own").frames.size(), 1u);
  EXPECT_FALSE(fs::exists(dir / "own" / "images" / "L" / "0001.png"));
  // A stop request: Cancelled, and the folder has no capture.json.
  std::stop_source stop;
  JobContext ctx;
  ctx.stop = stop.get_token();
  ctx.on_progress = [&](const ProgressInfo& p) {
    if (p.message.rfind("frame", 0) == 0) stop.request_stop();
  };
  EXPECT_THROW(synth::generate(o, test::test_subject(), dir / "own", ctx), Cancelled);
  EXPECT_FALSE(fs::exists(dir / "own" / "capture.json"));
  EXPECT_THROW(capture::read_capture(dir / "own"), InputError);
}

TEST(SynthGenerate, StillSubjectIsRigidAndBadOptionsAreInputErrors) {
  test::TempDir dir;
  const auto o = test::small_options(3, 96, 72, synth::MotionKind::kStill);
  synth::generate(o, test::test_subject(), dir / "s", JobContext{});
  const auto m0 = geometry::read_ply(dir / "s" / "ground_truth" / "mesh_0000.ply");
  const auto m2 = geometry::read_ply(dir / "s" / "ground_truth" / "mesh_0002.ply");
  ASSERT_EQ(m0.vertices.size(), m2.vertices.size());
  for (size_t i = 0; i < m0.vertices.size(); ++i) ASSERT_EQ(m0.vertices[i], m2.vertices[i]);
  auto bad = o;
  bad.frames = 0;
  EXPECT_THROW(synth::generate(bad, test::test_subject(), dir / "x", JobContext{}), InputError);
  int w = 0, h = 0;
  EXPECT_THROW(synth::parse_size("800by600", w, h), InputError);
  synth::parse_size("640x480", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_THROW(synth::parse_motion("dance"), InputError);
  EXPECT_THROW(synth::parse_subject("robot"), InputError);
  EXPECT_THROW(synth::parse_noise("lots"), InputError);
  EXPECT_EQ(synth::parse_motion("amc:/x/01_01.amc").amc_file, fs::path("/x/01_01.amc"));
}
