// Realistic rendering: supersampled cameras, the coverage rule of the masks, masks that differ
// from the pixel-centre rule only at the boundary and have the true area, lit colour images.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"
#include "core/synth/frame_render.hpp"
#include "core/synth/synth.hpp"
#include "core/util/file_io.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;

TEST(SynthRender, SupersampledCameraAndCoverageRule) {
  capture::Camera cam;
  cam.width = 40;
  cam.height = 30;
  cam.K << 50, 0, 19.5, 0, 50, 14.5, 0, 0, 1;
  const capture::Camera big = synth::supersampled(cam, 4);
  EXPECT_EQ(big.width, 160);
  // A pixel's 4x4 samples are centred on it: pixel (u, v) spans samples 4u..4u+3.
  const Eigen::Vector3d X(0.1, -0.05, 2.0);
  const Eigen::Vector3d p = cam.K * X, q = big.K * X;
  EXPECT_NEAR(q.x() / q.z(), 4 * p.x() / p.z() + 1.5, 1e-9);
  EXPECT_NEAR(q.y() / q.z(), 4 * p.y() / p.z() + 1.5, 1e-9);
  // Coverage: 7 of 16 samples out, 9 in, exactly 8 (a tie) in on alternate pixels only.
  const int counts[4] = {7, 8, 8, 9};
  cv::Mat cov = cv::Mat::zeros(4, 16, CV_8U), colour(4, 16, CV_8UC3, cv::Scalar(0, 0, 0)), c, m;
  for (int p = 0; p < 4; ++p)
    for (int k = 0; k < counts[p]; ++k) cov.at<uchar>(k / 4, 4 * p + k % 4) = 255;
  synth::downsample(colour, cov, 4, c, m);
  ASSERT_EQ(m.cols, 4);
  EXPECT_EQ(m.at<uchar>(0, 0), 0);
  EXPECT_EQ(m.at<uchar>(0, 1), 0);
  EXPECT_EQ(m.at<uchar>(0, 2), 255);
  EXPECT_EQ(m.at<uchar>(0, 3), 255);
  EXPECT_EQ(synth::realistic_supersampling(800, 600), 4);
  EXPECT_EQ(synth::realistic_supersampling(8192, 8192), 1);
}

namespace {

/// The true silhouette area (pixels) of a mesh through a camera: an 8x8 supersampled rendering.
double true_area(const geometry::Mesh& mesh, const capture::Camera& cam, const Eigen::Matrix4d& cft) {
  const cv::Mat big = render::render_silhouette(mesh, synth::supersampled(cam, 8), cft);
  return cv::countNonZero(big) / 64.0;
}

}  // namespace

TEST(SynthRender, RealisticMasksDifferOnlyAtTheBoundaryAndHaveTheTrueArea) {
  test::TempDir dir;
  auto o = test::small_options(2, 240, 180, synth::MotionKind::kWobble, 9);
  synth::generate(o, test::test_subject(), dir / "ideal", JobContext{});
  o.render = synth::RenderKind::kRealistic;
  synth::generate(o, test::test_subject(), dir / "real", JobContext{});
  const auto ideal = capture::read_capture(dir / "ideal"), real = capture::read_capture(dir / "real");
  capture::validate_images(real);
  EXPECT_EQ(read_json(dir / "real" / "capture.json")["generator"]["render"], "realistic");
  auto gl = render::create_headless_context();
  for (int t = 0; t < 2; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "mesh_%04d.ply", t);
    const geometry::Mesh gt = geometry::read_ply(dir / "real" / "ground_truth" / name);
    for (int c = 0; c < 3; ++c) {
      const cv::Mat mi = ideal.load_mask(c, t), mr = real.load_mask(c, t);
      cv::Mat edge, diff = mi != mr;
      cv::morphologyEx(mi, edge, cv::MORPH_GRADIENT, cv::Mat::ones(3, 3, CV_8U));
      const int changed = cv::countNonZero(diff), off_edge = cv::countNonZero(diff & ~edge);
      const double area = true_area(gt, real.cameras[c], real.camera_from_table(c, t));
      const double ai = cv::countNonZero(mi), ar = cv::countNonZero(mr);
      std::printf("camera %d frame %d: %d pixels differ (%d off the boundary), area true %.1f realistic %.0f ideal %.0f\n",
                  c, t, changed, off_edge, area, ar, ai);
      EXPECT_GT(changed, 0);
      EXPECT_EQ(off_edge, 0);
      EXPECT_LT(changed, cv::countNonZero(edge) / 2);
      EXPECT_NEAR(ar, area, 0.01 * area);
    }
  }
  // Colour: antialiased on the backdrop, differently lit than the ideal headlight shading.
  const cv::Mat ci = ideal.load_image(0, 0), cr = real.load_image(0, 0);
  EXPECT_EQ(cr.at<cv::Vec3b>(0, 0), cv::Vec3b(synth::kBackdropRgb[2], synth::kBackdropRgb[1], synth::kBackdropRgb[0]));
  cv::Mat d;
  cv::absdiff(ci, cr, d);
  EXPECT_GT(cv::mean(d)[0] + cv::mean(d)[1] + cv::mean(d)[2], 1.0);
}
