// Texture baking on a synthetic turntable capture of the textured fixture subject with its true
// rest mesh and poses: the holdout camera's image is reproduced by the baked texture.
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/render/gl_context.hpp"
#include "core/render/depth_raster.hpp"
#include "core/texture/texture_bake.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"
#include "tests/texture/textured_fixture.hpp"

using namespace tt;

namespace {

constexpr int kFrames = 12;

struct Scene {
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> poses;
  capture::Capture cap;
  std::vector<cv::Mat> images, masks;  // [c * kFrames + t]
};

const Scene& scene() {
  static const Scene s = [] {
    Scene s;
    s.model = test::fixture_model(0.015);
    s.poses = test::fixture_poses(s.model.skeleton, kFrames);
    s.cap = test::fixture_capture(kFrames);
    auto ctx = render::create_headless_context();
    for (int c = 0; c < static_cast<int>(s.cap.cameras.size()); ++c)
      for (int t = 0; t < kFrames; ++t) {
        cv::Mat img, mask;
        test::render_fixture_view(s.model, s.poses[t], s.cap, c, t, img, mask);
        s.images.push_back(img);
        s.masks.push_back(mask);
      }
    return s;
  }();
  return s;
}

/// The model posed by θ with its atlas and texture, rendered into a camera (current context).
cv::Mat render_textured(const body::SkinnedModel& model, const texture::UvAtlas& atlas, const cv::Mat& tex,
                        const Eigen::VectorXd& pose, const capture::Camera& cam, const Eigen::Matrix4d& camera_from_table) {
  const geometry::Mesh posed = texture::atlas_mesh(body::pose_mesh(model, pose), atlas);
  render::Framebuffer fb(cam.width, cam.height);
  fb.clear();
  render::CameraRenderer r;
  render::GpuMesh g(posed);
  render::Texture t(tex);
  r.draw(g, cam, camera_from_table, render::ShadeMode::kTexture, &t);
  return fb.read_bgr();
}

/// Mean absolute error (0..255, over channels) inside a mask.
double mae_inside(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d, mask);
  return (m[0] + m[1] + m[2]) / 3.0;
}

}  // namespace

TEST(DepthRaster, AgreesWithTheGlRenderer) {
  const Scene& s = scene();
  auto ctx = render::create_headless_context();
  const int c = 1, t = 3;
  const auto& cam = s.cap.cameras[c];
  const geometry::Mesh posed = body::pose_mesh(s.model, s.poses[t]);
  render::Framebuffer fb(cam.width, cam.height);
  fb.clear();
  render::CameraRenderer r;
  render::GpuMesh g(posed);
  r.draw(g, cam, s.cap.camera_from_table(c, t), render::ShadeMode::kSilhouette, nullptr, 0.05f, 50.f);
  const cv::Mat gl = fb.read_depth(0.05f, 50.f);
  const cv::Mat cpu = render::render_depth(posed.vertices, posed.triangles, capture::Projector(cam, s.cap.camera_from_table(c, t)));
  int both = 0, either = 0, close = 0;
  for (int y = 0; y < gl.rows; ++y)
    for (int x = 0; x < gl.cols; ++x) {
      const float a = gl.at<float>(y, x), b = cpu.at<float>(y, x);
      either += (a > 0 || b > 0);
      if (a > 0 && b > 0) {
        ++both;
        close += std::abs(a - b) < 0.003f;
      }
    }
  ASSERT_GT(either, 5000);
  std::printf("depth raster: coverage IoU %.4f, %.2f%% of shared pixels within 3 mm of GL\n", double(both) / either, 100.0 * close / both);
  EXPECT_GT(double(both) / either, 0.99);
  EXPECT_GT(double(close) / both, 0.99);
}

TEST(PushPull, FillsHolesAndKeepsKnownTexels) {
  cv::Mat col(64, 64, CV_32FC3, cv::Scalar::all(0)), w(64, 64, CV_32F, cv::Scalar(0));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if ((x < 20 || x > 40) && (x + y) % 3 == 0) {
        col.at<cv::Vec3f>(y, x) = x < 20 ? cv::Vec3f(10, 20, 30) : cv::Vec3f(200, 100, 50);
        w.at<float>(y, x) = 1;
      }
  cv::Mat known = col.clone();
  texture::push_pull_fill(col, w);
  double changed = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      if (w.at<float>(y, x) > 0) changed += cv::norm(col.at<cv::Vec3f>(y, x) - known.at<cv::Vec3f>(y, x));
      if (x < 15) {
        EXPECT_NEAR(col.at<cv::Vec3f>(y, x)[2], 30.f, 1e-3f);  // constant region stays constant
      }
    }
  EXPECT_EQ(changed, 0.0);
  const float mid = col.at<cv::Vec3f>(32, 30)[0];  // between the two colours
  EXPECT_GT(mid, 10.f);
  EXPECT_LT(mid, 200.f);
}

TEST(TextureBake, HoldoutViewIsReproducedAndSeamsAreInvisible) {
  const Scene& s = scene();
  texture::AtlasOptions aopt;
  aopt.texture_size = 1024;
  const auto atlas = texture::build_uv_atlas(s.model.rest, aopt);

  // Write the capture to disk and bake through the Capture reader (images loaded per view).
  test::TempDir dir;
  capture::Capture cap = s.cap;
  cap.root = dir.path();
  capture::write_capture_json(cap);
  for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c)
    for (int t = 0; t < kFrames; ++t) {
      capture::write_image(cap, c, t, s.images[c * kFrames + t]);
      capture::write_mask(cap, c, t, s.masks[c * kFrames + t]);
    }
  const capture::Capture read = capture::read_capture(dir.path());
  const auto t0 = std::chrono::steady_clock::now();
  const auto baked = texture::bake_texture(s.model, atlas, s.poses, read);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("bake: %zu triangles, %d views, %dx%d atlas, %.1f%% of surface texels seen, %.2f%% samples rejected, %.2f s\n",
              s.model.rest.triangles.size(), baked.views_used, atlas.texture_size, atlas.texture_size,
              100 * baked.seen_fraction, 100 * baked.rejected_fraction, secs);
  EXPECT_EQ(baked.views_used, 2 * kFrames);
  EXPECT_GT(baked.seen_fraction, 0.93);  // soles, crotch and armpits are never seen
  ASSERT_EQ(baked.texture_bgr.type(), CV_8UC3);

  // Holdout camera: the textured model against the holdout image, inside the silhouette.
  auto ctx = render::create_headless_context();
  const int hc = read.holdout_cameras().at(0);
  double worst = 0, sum = 0;
  std::vector<cv::Mat> tiles_gt, tiles_tex;
  for (int t : {0, 4, 7, 10}) {
    const cv::Mat img = render_textured(s.model, atlas, baked.texture_bgr, s.poses[t], read.cameras[hc], read.camera_from_table(hc, t));
    const double e = mae_inside(img, s.images[hc * kFrames + t], s.masks[hc * kFrames + t]);
    std::printf("holdout frame %d: mean absolute error %.2f/255 inside the silhouette\n", t, e);
    worst = std::max(worst, e);
    sum += e;
    tiles_gt.push_back(s.images[hc * kFrames + t]);
    tiles_tex.push_back(img);
  }
  std::printf("holdout: mean absolute error %.2f/255 (worst frame %.2f/255), criterion < 12/255\n", sum / 4, worst);
  EXPECT_LT(worst, 12.0);

  // Contact sheet: the torso close up from front, side and back (ground truth above, baked
  // texture below), holdout frames, and the atlas.
  const Eigen::Vector3d target(0, 0, 1.2);
  std::vector<cv::Mat> close_gt, close_tex;
  double torso = 0;
  for (double az : {90.0, 0.0, -90.0, 180.0, 45.0}) {
    const double a = az * M_PI / 180.0;
    capture::Capture one;
    one.cameras.push_back(test::look_at_camera("c", capture::CameraRole::kHoldout,
                                               Eigen::Vector3d(1.3 * std::cos(a), 1.3 * std::sin(a), 1.3), target, 300, 300, 420));
    one.frames.resize(1);
    cv::Mat gt, mask;
    test::render_fixture_view(s.model, s.poses[0], one, 0, 0, gt, mask);
    const cv::Mat tex = render_textured(s.model, atlas, baked.texture_bgr, s.poses[0], one.cameras[0], one.camera_from_table(0, 0));
    torso = std::max(torso, mae_inside(tex, gt, mask));
    close_gt.push_back(gt);
    close_tex.push_back(tex);
  }
  std::printf("torso close-ups: worst mean absolute error %.2f/255\n", torso);
  EXPECT_LT(torso, 12.0);
  cv::Mat r1, r2, r3, r4, atlas_small, sheet;
  cv::hconcat(close_gt, r1);
  cv::hconcat(close_tex, r2);
  cv::hconcat(tiles_gt, r3);
  cv::hconcat(tiles_tex, r4);
  cv::resize(r3, r3, cv::Size(r1.cols, r3.rows * r1.cols / r3.cols));
  cv::resize(r4, r4, cv::Size(r1.cols, r4.rows * r1.cols / r4.cols));
  cv::Mat torso_rows;
  cv::vconcat(r1, r2, torso_rows);
  cv::imwrite((test::output_dir() / "texture_torso_closeups.png").string(), torso_rows);
  cv::vconcat(std::vector<cv::Mat>{r1, r2, r3, r4}, sheet);
  cv::resize(baked.texture_bgr, atlas_small, cv::Size(sheet.rows, sheet.rows));
  cv::hconcat(sheet, atlas_small, sheet);
  const auto out = test::output_dir() / "texture_contact_sheet.png";
  cv::imwrite(out.string(), sheet);
  cv::imwrite((test::output_dir() / "texture_atlas.png").string(), baked.texture_bgr);
  std::printf("contact sheet: %s\n", out.string().c_str());
}

TEST(TextureBake, OutliersInOneViewAreRejected) {
  const Scene& s = scene();
  texture::AtlasOptions aopt;
  aopt.texture_size = 512;
  const auto atlas = texture::build_uv_atlas(s.model.rest, aopt);
  auto bake = [&](bool corrupt) {
    std::vector<int> recon = s.cap.reconstruct_cameras();
    return texture::bake_texture(s.model, atlas, s.poses, static_cast<int>(recon.size()) * kFrames, [&](int i) {
      const int c = recon[i / kFrames], t = i % kFrames;
      texture::BakeView v;
      v.camera = &s.cap.cameras[c];
      v.camera_from_table = s.cap.camera_from_table(c, t);
      v.pose = t;
      v.image = s.images[c * kFrames + t].clone();
      v.mask = s.masks[c * kFrames + t];
      if (corrupt && c == recon[0] && t == 0) cv::circle(v.image, {200, 110}, 40, cv::Scalar(255, 0, 255), cv::FILLED);  // a glare
      return v;
    });
  };
  const auto clean = bake(false), bad = bake(true);
  cv::Mat d;
  cv::absdiff(clean.texture_bgr, bad.texture_bgr, d);
  cv::Mat dmax;
  cv::transform(d, dmax, cv::Matx13f(1, 1, 1));
  const double changed = cv::countNonZero(dmax > 60) / static_cast<double>(d.total());
  std::printf("one corrupted view: %.4f%% of texels changed by more than 60/255\n", 100 * changed);
  EXPECT_LT(changed, 0.001);
}

TEST(TextureBake, BadInputIsReported) {
  const Scene& s = scene();
  texture::AtlasOptions aopt;
  aopt.texture_size = 128;
  const auto atlas = texture::build_uv_atlas(s.model.rest, aopt);
  std::vector<Eigen::VectorXd> few(s.poses.begin(), s.poses.begin() + 3);
  EXPECT_THROW(texture::bake_texture(s.model, atlas, few, s.cap), InputError);
  EXPECT_THROW(texture::bake_texture(s.model, atlas, s.poses, 1, [&](int) {
                 texture::BakeView v;
                 v.camera = &s.cap.cameras[0];
                 v.image = cv::Mat(10, 10, CV_8UC3);
                 return v;
               }),
               InputError);
}
