// Camera layouts: the ring36 preset's frames, size and geometry, the whole body in every image.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;

TEST(SynthLayout, Ring36PresetFramesSizeGeometryAndWholeBodyInView) {
  synth::SynthOptions o;
  synth::use_layout(o, synth::CameraLayout::kRing36);
  EXPECT_EQ(o.frames, 36);
  EXPECT_EQ(o.step_deg, 10.0);
  EXPECT_EQ(o.width, 1024);
  EXPECT_EQ(o.height, 768);
  EXPECT_EQ(synth::parse_layout("ring36"), synth::CameraLayout::kRing36);
  EXPECT_THROW(synth::parse_layout("foo"), InputError);
  // Every frame of the preset, at a smaller size (the geometry does not depend on it).
  o.width = 160;
  o.height = 120;
  o.motion.kind = synth::MotionKind::kWobble;
  test::TempDir dir;
  synth::generate(o, synth::mannequin(), dir / "r", JobContext{});
  const auto cap = capture::read_capture(dir / "r");
  ASSERT_EQ(cap.frames.size(), 36u);
  ASSERT_EQ(cap.cameras.size(), 3u);
  EXPECT_NEAR(capture::estimate_turntable_motion(cap).step_deg, 10.0, 1e-6);
  const Eigen::Vector3d l = cap.cameras[0].center_world(), r = cap.cameras[1].center_world(),
                        h = cap.cameras[2].center_world();
  EXPECT_NEAR(l.z(), 1.4, 1e-6);
  EXPECT_NEAR(l.head<2>().norm(), 2.6, 1e-6);
  EXPECT_NEAR(r.z(), 2.0, 1e-6);
  const Eigen::Vector3d r_axis = cap.cameras[1].world_to_camera.block<1, 3>(2, 0).transpose();
  EXPECT_NEAR(std::asin(-r_axis.z()) * 180 / M_PI, 25.0, 0.5);
  EXPECT_NEAR(std::remainder(std::atan2(r.y(), r.x()) - std::atan2(l.y(), l.x()), 2 * M_PI) * 180 / M_PI, 60.0, 1e-6);
  const Eigen::Vector3d h_axis = cap.cameras[2].world_to_camera.block<1, 3>(2, 0).transpose();
  EXPECT_NEAR(h.z(), 0.4, 1e-6);
  EXPECT_GT(h_axis.z(), 0.05);  // looking up
  EXPECT_TRUE(cap.cameras[2].is_holdout());
  EXPECT_NE(cap.cameras[0].K(0, 0), cap.cameras[1].K(0, 0));
  for (size_t t = 0; t < cap.frames.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "mesh_%04zu.ply", t);
    const geometry::Mesh gt = geometry::read_ply(dir / "r" / "ground_truth" / name);
    for (int c = 0; c < 3; ++c) {
      const capture::Projector P(cap.cameras[c], cap.camera_from_table(c, static_cast<int>(t)));
      for (const auto& v : gt.vertices) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(P.project(v.cast<double>(), uv));
        ASSERT_TRUE(uv.x() >= 1 && uv.y() >= 1 && uv.x() <= o.width - 2 && uv.y() <= o.height - 2)
            << "camera " << c << " frame " << t;
      }
    }
  }
  EXPECT_GT(test::worst_reprojection_iou(cap), 0.99);
  EXPECT_EQ(read_json(dir / "r" / "capture.json")["generator"]["layout"], "ring36");
}

TEST(SynthLayout, Ring36AtItsOwnSize) {
  synth::SynthOptions o;
  synth::use_layout(o, synth::CameraLayout::kRing36);
  o.frames = 1;
  o.motion.kind = synth::MotionKind::kStill;
  test::TempDir dir;
  synth::generate(o, test::test_subject(), dir / "r", JobContext{});
  const auto cap = capture::read_capture(dir / "r");
  capture::validate_images(cap);
  EXPECT_EQ(cap.cameras[0].width, 1024);
  EXPECT_EQ(cap.cameras[0].height, 768);
  EXPECT_EQ(cap.load_image(0, 0).cols, 1024);
}
