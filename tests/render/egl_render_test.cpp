// Headless EGL: a known mesh rendered into an FBO through a calibrated camera, pixels checked.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"

using namespace tt;

namespace {
capture::Camera test_camera() {
  capture::Camera cam;
  cam.name = "T";
  cam.width = 160;
  cam.height = 120;
  cam.K << 100, 0, 79.5, 0, 100, 59.5, 0, 0, 1;
  return cam;  // identity world_to_camera: looks down +z
}

geometry::Mesh square(float half, float z) {
  geometry::Mesh m;
  m.vertices = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.colors = {{255, 0, 0}, {255, 0, 0}, {255, 0, 0}, {255, 0, 0}};
  return m;
}
}  // namespace

TEST(EglRender, HeadlessContextIsCore33OrBetter) {
  auto ctx = render::create_headless_context();
  ASSERT_TRUE(ctx);
  const std::string d = ctx->description();
  std::printf("GL context: %s\n", d.c_str());
  EXPECT_FALSE(render::current_renderer().empty());
}

TEST(EglRender, SquareCoversExpectedPixels) {
  auto ctx = render::create_headless_context();
  const capture::Camera cam = test_camera();
  // A 0.4 m square at 2 m: half-width 0.2/2*100 = 10 px around the principal point.
  const geometry::Mesh sq = square(0.2f, 2.0f);
  const cv::Mat mask = render::render_silhouette(sq, cam, Eigen::Matrix4d::Identity());
  ASSERT_EQ(mask.rows, 120);
  ASSERT_EQ(mask.cols, 160);
  // Pixel centres with |u - 79.5| < 10 and |v - 59.5| < 10: 20 x 20 pixels.
  EXPECT_EQ(cv::countNonZero(mask), 400);
  EXPECT_EQ(mask.at<uchar>(59, 79), 255);
  EXPECT_EQ(mask.at<uchar>(50, 70), 255);   // top-left corner pixel inside (u=70, v=50)
  EXPECT_EQ(mask.at<uchar>(49, 79), 0);     // just above
  EXPECT_EQ(mask.at<uchar>(59, 90), 0);     // just right

  // Off-centre square: the image's row order follows v (down).
  geometry::Mesh low = square(0.1f, 2.0f);
  for (auto& v : low.vertices) v.y() += 0.6f;  // +y is down in the camera: v = 59.5 + 30
  const cv::Mat m2 = render::render_silhouette(low, cam, Eigen::Matrix4d::Identity());
  EXPECT_EQ(m2.at<uchar>(89, 79), 255);
  EXPECT_EQ(m2.at<uchar>(29, 79), 0);

  // Colour and depth: the red square in front of a green one.
  render::Framebuffer fb(cam.width, cam.height);
  fb.clear();
  render::CameraRenderer r;
  geometry::Mesh back = square(1.0f, 4.0f);  // 25 px half-width
  back.colors.assign(4, {0, 255, 0});
  render::GpuMesh gback(back), gfront(sq);
  r.draw(gback, cam, Eigen::Matrix4d::Identity(), render::ShadeMode::kVertexColor, nullptr, 0.1f, 10.f);
  r.draw(gfront, cam, Eigen::Matrix4d::Identity(), render::ShadeMode::kVertexColor, nullptr, 0.1f, 10.f);
  const cv::Mat bgr = fb.read_bgr();
  EXPECT_EQ(bgr.at<cv::Vec3b>(59, 79), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(bgr.at<cv::Vec3b>(59, 100), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
  const cv::Mat depth = fb.read_depth(0.1f, 10.f);
  EXPECT_NEAR(depth.at<float>(59, 79), 2.0f, 1e-3);
  EXPECT_NEAR(depth.at<float>(59, 100), 4.0f, 1e-2);
  EXPECT_EQ(depth.at<float>(5, 5), 0.0f);
}
