// CPU silhouette rasteriser: pixel-centre rule, shared edges, front faces only, XOR count,
// and agreement with the GL back end (headless EGL).
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/track/capsule_figure.hpp"
#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"

using namespace tt;
using namespace tt::track;

namespace {
ProjectedMesh pts(std::vector<Eigen::Vector2f> p) {
  ProjectedMesh m;
  m.uv = std::move(p);
  m.ok.assign(m.uv.size(), 1);
  return m;
}
long long count(const MaskBuffer& b) { return cv::countNonZero(b.mask); }

geometry::Mesh icosphere_like(float r, int n) {
  // UV sphere: closed, counter-clockwise seen from outside.
  geometry::Mesh m;
  m.vertices.push_back({0, 0, r});
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const float th = static_cast<float>(M_PI * i / n), ph = static_cast<float>(M_PI * j / n);
      m.vertices.push_back({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th)});
    }
  m.vertices.push_back({0, 0, -r});
  const int last = static_cast<int>(m.vertices.size()) - 1;
  auto id = [&](int i, int j) { return 1 + (i - 1) * 2 * n + (j % (2 * n)); };
  for (int j = 0; j < 2 * n; ++j) {
    m.triangles.push_back({0, id(1, j), id(1, j + 1)});
    m.triangles.push_back({last, id(n - 1, j + 1), id(n - 1, j)});
  }
  for (int i = 1; i < n - 1; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}
}  // namespace

TEST(Raster, PixelCentreRuleOnIntegerSquaresTilesExactly) {
  // Four 10x10 squares with corners on pixel centres, each as two triangles (both windings):
  // every covered centre is drawn by exactly one triangle, so counts add up to 400.
  MaskBuffer all, one;
  long long sum = 0;
  for (int sy = 0; sy < 2; ++sy)
    for (int sx = 0; sx < 2; ++sx) {
      const float x0 = 10.f + 10 * sx, y0 = 10.f + 10 * sy;
      auto p = pts({{x0, y0}, {x0 + 10, y0}, {x0 + 10, y0 + 10}, {x0, y0 + 10}});
      const std::vector<geometry::Tri> tris = {{0, 1, 2}, {0, 3, 2}};  // mixed orientation
      for (const auto& t : tris) {
        rasterise_silhouette(p, {t}, 64, 48, false, one);
        sum += count(one);
      }
    }
  EXPECT_EQ(sum, 400);
  // Same squares drawn together cover exactly the 20x20 block of centres owned by the union.
  auto p = pts({{10, 10}, {30, 10}, {30, 30}, {10, 30}});
  rasterise_silhouette(p, {{0, 1, 2}, {0, 2, 3}}, 64, 48, false, all);
  EXPECT_EQ(count(all), 400);
  // The box holds every drawn pixel (it may be one pixel larger than the tight box).
  const PixelBox tight = nonzero_box(all.mask);
  EXPECT_EQ(tight.x1 - tight.x0, 20);
  EXPECT_LE(all.box.x0, tight.x0);
  EXPECT_GE(all.box.x1, tight.x1);
  EXPECT_LE(all.box.x1 - all.box.x0, 21);
}

TEST(Raster, NonIntegerTriangleMatchesCentreTest) {
  auto p = pts({{3.3f, 2.7f}, {40.6f, 9.2f}, {12.1f, 33.9f}});
  MaskBuffer b;
  rasterise_silhouette(p, {{0, 1, 2}}, 50, 40, false, b);
  long long expect = 0;
  auto edge = [](Eigen::Vector2f a, Eigen::Vector2f c, Eigen::Vector2f q) {
    return (c.x() - a.x()) * (q.y() - a.y()) - (c.y() - a.y()) * (q.x() - a.x());
  };
  int mismatches = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 50; ++x) {
      const Eigen::Vector2f q(x, y);
      const float e0 = edge(p.uv[0], p.uv[1], q), e1 = edge(p.uv[1], p.uv[2], q), e2 = edge(p.uv[2], p.uv[0], q);
      const bool in = (e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0);
      expect += in;
      if (in != (b.mask.at<uchar>(y, x) != 0)) {
        // Only centres within the 1/256-pixel vertex snapping of an edge may differ.
        const float len[3] = {(p.uv[1] - p.uv[0]).norm(), (p.uv[2] - p.uv[1]).norm(), (p.uv[0] - p.uv[2]).norm()};
        const float dist = std::min({std::abs(e0) / len[0], std::abs(e1) / len[1], std::abs(e2) / len[2]});
        EXPECT_LT(dist, 0.01f) << "pixel " << x << "," << y;
        ++mismatches;
      }
    }
  EXPECT_LE(mismatches, 2);
  EXPECT_NEAR(static_cast<double>(count(b)), static_cast<double>(expect), 2.0);
  EXPECT_GT(expect, 300);
}

TEST(Raster, ClippedAtImageBorderAndBehindCamera) {
  auto p = pts({{-50, -50}, {100, -40}, {-30, 100}});
  MaskBuffer b;
  rasterise_silhouette(p, {{0, 1, 2}}, 32, 24, false, b);
  EXPECT_EQ(count(b), 32 * 24 - cv::countNonZero(b.mask == 0));
  EXPECT_EQ(b.box.x0, 0);
  EXPECT_EQ(b.box.y1, 24);
  p.ok[1] = 0;  // a vertex behind the camera: the triangle is skipped
  rasterise_silhouette(p, {{0, 1, 2}}, 32, 24, false, b);
  EXPECT_EQ(count(b), 0);
  EXPECT_TRUE(b.box.empty());
}

TEST(Raster, FrontFacesAloneGiveTheSilhouetteOfAClosedMesh) {
  const geometry::Mesh sphere = icosphere_like(0.5f, 24);
  capture::Camera cam;
  cam.width = 120;
  cam.height = 100;
  cam.K << 100, 0, 59.5, 0, 100, 49.5, 0, 0, 1;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(2, 3) = 2.0;
  ProjectedMesh p;
  project_vertices(capture::Projector(cam, T), sphere.vertices, p);
  MaskBuffer front, both;
  rasterise_silhouette(p, sphere.triangles, cam.width, cam.height, true, front);
  rasterise_silhouette(p, sphere.triangles, cam.width, cam.height, false, both);
  EXPECT_EQ(cv::countNonZero(front.mask != both.mask), 0);
  // Disc of radius ~ 100 * 0.5 / sqrt(2^2 - 0.5^2) px.
  const double r = 100 * 0.5 / std::sqrt(4.0 - 0.25);
  EXPECT_NEAR(count(front), M_PI * r * r, 0.03 * M_PI * r * r);
}

TEST(Raster, XorCountMatchesOpenCv) {
  cv::Mat in = cv::Mat::zeros(60, 80, CV_8UC1);
  cv::circle(in, {40, 30}, 15, 200, -1);
  const InputMask im = prepare_input_mask(in);
  auto p = pts({{20, 10}, {70, 20}, {30, 55}});
  MaskBuffer b;
  rasterise_silhouette(p, {{0, 1, 2}}, 80, 60, false, b);
  cv::Mat x;
  cv::bitwise_xor(b.mask, im.mask, x);
  EXPECT_EQ(xor_count(b, im), cv::countNonZero(x));
  EXPECT_EQ(im.count, cv::countNonZero(in));
  // Reuse clears the old box.
  auto q = pts({{1, 1}, {5, 1}, {1, 5}});
  rasterise_silhouette(q, {{0, 1, 2}}, 80, 60, false, b);
  EXPECT_LT(count(b), 20);
}

TEST(Raster, CpuAndGlBackEndsAgree) {
  const body::SkinnedModel fig = capsule_figure(0.03);
  TrackInput rig = capsule_rig(3, 320, 240, 30.0, true);
  auto poses = wobble_poses(fig.skeleton, 3, 8.0);
  std::unique_ptr<SilhouetteRenderer> gl;
  try {
    gl = make_silhouette_renderer(RenderBackend::kGl, fig.rest);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no GL: " << e.what();
  }
  const auto cpu = make_silhouette_renderer(RenderBackend::kCpu, fig.rest);
  const TrackProblem prob(fig, [&] {
    TrackInput r = rig;
    for (auto& f : r.masks)
      for (auto& m : f) m = cv::Mat::zeros(240, 320, CV_8UC1);
    return r;
  }(), {});
  for (int t = 0; t < 3; ++t) {
    const auto posed = prob.posed_vertices(poses[t]);
    for (int k = 0; k < 2; ++k) {
      MaskBuffer a, b;
      cpu->render(posed, rig.camera(k), rig.camera_from_table(k, t), a);
      gl->render(posed, rig.camera(k), rig.camera_from_table(k, t), b);
      const long long area = cv::countNonZero(a.mask);
      const long long diff = cv::countNonZero(a.mask != b.mask);
      std::printf("frame %d view %d: area %lld px, CPU/GL XOR %lld px (%.4f%%)\n", t, k, area, diff,
                  100.0 * diff / area);
      EXPECT_GT(area, 1500);
      EXPECT_LT(diff, 0.001 * area);
    }
  }
}
