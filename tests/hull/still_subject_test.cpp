// Integration: a 30-frame, 2-camera, 800x600 turntable capture of a still, human-sized subject
// (exact masks of a union of ellipsoids; built here until the synthetic generator is in use),
// read back through the capture folder and meshed at the hull command's path.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/geometry/closest_point.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "tests/hull/hull_scene.hpp"
#include "tests/test_support.hpp"

using namespace tt;
using namespace tt::test;

namespace {

capture::Capture write_scene(const TurntableScene& s, const fs::path& root) {
  capture::Capture cap;
  cap.root = root;
  cap.cameras = s.cameras;
  for (int t = 0; t < s.frames; ++t) cap.frames.push_back({t, s.table_to_world[static_cast<size_t>(t)]});
  capture::Camera h = s.cameras[0];
  h.name = "holdout";
  h.role = capture::CameraRole::kHoldout;
  cap.cameras.push_back(h);
  capture::write_capture_json(cap);
  const int nc = static_cast<int>(s.cameras.size());
  parallel_for(0, static_cast<size_t>(nc * s.frames), [&](size_t i) {
    const int c = static_cast<int>(i) / s.frames, t = static_cast<int>(i) % s.frames;
    capture::write_mask(cap, c, t, s.masks[i]);
    // The holdout camera sees nothing: it would empty the hull if it were ever used.
    if (c == 0) capture::write_mask(cap, nc, t, cv::Mat::zeros(s.masks[i].size(), CV_8UC1));
  });
  return capture::read_capture(root);
}

}  // namespace

TEST(StillSubject, ThirtyFramesTwoCamerasSingleClosedManifoldContainingTheBody) {
  const TurntableScene scene = make_turntable_scene(30);
  TempDir dir;
  const capture::Capture cap = write_scene(scene, dir.path());
  const auto cams = cap.reconstruct_cameras();
  ASSERT_EQ(cams.size(), 2u);  // never the holdout one
  std::vector<int> frames;
  for (int t = 0; t < 30; ++t) frames.push_back(t);
  const auto sils = silhouette::load_silhouettes(cap, cams, frames, 0.f, {}, {});
  const hull::Piece piece = hull::capture_piece(cap, sils);
  ASSERT_EQ(piece.views.size(), 60u);

  const double voxel = 0.008;
  hull::Options opt;
  opt.voxel_m = voxel;
  hull::Stats st;
  const geometry::Mesh m = hull::extract({piece}, opt, {}, &st);
  const auto topo = geometry::analyse_topology(m);
  std::printf("[still] %zu vertices, %zu triangles, closed %d manifold %d, components %d (dropped %d), box %.2fx%.2fx%.2f, "
              "%lld surface cells, %lld closure, %.2f s\n",
              m.vertices.size(), m.triangles.size(), topo.closed, topo.manifold, st.components, st.dropped_components,
              st.box.size().x(), st.box.size().y(), st.box.size().z(), st.surface_cells, st.closure_cells, st.seconds);
  EXPECT_TRUE(topo.closed);
  EXPECT_TRUE(topo.manifold);
  EXPECT_TRUE(topo.oriented);
  EXPECT_EQ(topo.components, 1);
  EXPECT_EQ(st.closure_cells, 0);
  EXPECT_GT(geometry::signed_volume(m), 0.0);

  // Every vertex projects inside every mask or within 1 px of its boundary.
  double worst = -1e9;
  for (const auto& v : piece.views) {
    const capture::Projector pr(v.camera, v.camera_from_piece);
    for (const auto& x : m.vertices) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(pr.project(x.cast<double>(), uv));
      worst = std::max(worst, static_cast<double>(v.silhouette->sample(uv.x(), uv.y())));
    }
  }
  std::printf("[still] worst vertex reprojection %.2f px outside a mask boundary\n", worst);
  EXPECT_LT(worst, 1.0);

  // The hull contains the true body: no surface point lies more than one voxel outside it.
  const geometry::TriangleTree tree(m);
  const hull::HullField field({piece}, 0.1);
  const auto truth = body_surface_points(scene.body);
  int outside = 0;
  double worst_out = 0;
  for (const auto& x : truth) {
    if (field.value(x) < 0.f) continue;  // inside every silhouette cone
    const double d = tree.distance(x.cast<float>());
    worst_out = std::max(worst_out, d);
    if (d > voxel) ++outside;
  }
  std::printf("[still] %zu ground-truth points, worst %.2f mm outside the hull\n", truth.size(), worst_out * 1e3);
  EXPECT_EQ(outside, 0);
  // And the box was found by itself around the subject.
  EXPECT_LT(st.box.lo.z(), 0.0f);
  EXPECT_GT(st.box.hi.z(), 1.75f);
  EXPECT_LT(st.box.size().x(), 1.4f);  // the body spans 0.85 m
}
