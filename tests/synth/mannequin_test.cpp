// The mannequin: a closed, human-proportioned, skinned and coloured body around a skeleton.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/body/skinning.hpp"
#include "core/synth/mannequin.hpp"
#include "core/synth/pose_tools.hpp"
#include "tests/synth/test_skeleton.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {
const synth::Subject& test_mannequin() {
  static const synth::Subject s = synth::build_mannequin(test::small_human_skeleton());
  return s;
}
}  // namespace

TEST(Mannequin, ClosedSingleBodyOfHumanSize) {
  const auto t0 = std::chrono::steady_clock::now();
  const synth::Subject& s = test_mannequin();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const geometry::Mesh posed = body::pose_mesh(s.model, s.base_pose);
  const auto topo = geometry::analyse_topology(posed);
  std::printf("mannequin: %zu vertices, %zu triangles, built in %.2f s\n", posed.vertices.size(),
              posed.triangles.size(), secs);
  EXPECT_EQ(topo.components, 1);
  EXPECT_TRUE(topo.closed);
  EXPECT_TRUE(topo.manifold);
  EXPECT_GT(geometry::signed_volume(posed), 0.04);  // an adult is about 0.065 m^3
  EXPECT_LT(geometry::signed_volume(posed), 0.11);
  EXPECT_GE(posed.triangles.size(), 15000u);
  EXPECT_LE(posed.triangles.size(), 60000u);
  const geometry::Box3 box = geometry::bounding_box(posed.vertices);
  std::printf("A-pose box: x %.3f..%.3f y %.3f..%.3f z %.3f..%.3f\n", box.lo.x(), box.hi.x(), box.lo.y(), box.hi.y(),
              box.lo.z(), box.hi.z());
  EXPECT_NEAR(box.lo.z(), 0.0, 0.006);  // soles on the table
  EXPECT_GT(box.hi.z(), 1.65);
  EXPECT_LT(box.hi.z(), 1.85);
}

TEST(Mannequin, WeightsAreValidAndPosingTheRestGivesTheMeshedShape) {
  const synth::Subject& s = test_mannequin();
  const auto& w = s.model.weights;
  ASSERT_EQ(w.size(), s.model.rest.vertices.size());
  int multi = 0;
  for (size_t k = 0; k < w.size(); ++k) {
    float sum = 0;
    int used = 0;
    for (int i = 0; i < body::kMaxInfluences; ++i) {
      if (w.bone[k][i] >= 0) {
        ++used;
        EXPECT_GT(w.weight[k][i], 0.f);
        EXPECT_LT(w.bone[k][i], s.model.skeleton.bone_count());
      } else {
        EXPECT_EQ(w.weight[k][i], 0.f);
      }
      sum += w.weight[k][i];
    }
    ASSERT_NEAR(sum, 1.f, 1e-5f) << "vertex " << k;
    ASSERT_GE(used, 1);
    multi += used > 1;
  }
  EXPECT_GT(multi, static_cast<int>(w.size() / 10));  // smooth blending at the joints
  // Eq. 2 at the base pose reproduces the A-pose the body was meshed in: feet on the table.
  const geometry::Mesh posed = body::pose_mesh(s.model, s.base_pose);
  EXPECT_NEAR(geometry::bounding_box(posed.vertices).lo.z(), 0.0, 0.006);
}

TEST(Mannequin, ArmsAwayFromTheBodyAndColoursNotFlat) {
  const synth::Subject& s = test_mannequin();
  for (int side : {1, -1}) {
    const double down = synth::arm_down_angle_deg(s.model.skeleton, s.base_pose, side);
    EXPECT_NEAR(down, 45.0, 1.0) << "side " << side;
  }
  EXPECT_TRUE(s.model.skeleton.clamp(s.base_pose).isApprox(s.base_pose));
  // Colours vary: several distinct hues and a spread of brightness.
  ASSERT_EQ(s.model.rest.colors.size(), s.model.rest.vertices.size());
  double mean = 0, sq = 0;
  for (const auto& c : s.model.rest.colors) {
    const double g = (c[0] + c[1] + c[2]) / 3.0;
    mean += g;
    sq += g * g;
  }
  mean /= s.model.rest.colors.size();
  const double sd = std::sqrt(sq / s.model.rest.colors.size() - mean * mean);
  std::printf("vertex colour brightness mean %.1f sd %.1f\n", mean, sd);
  EXPECT_GT(sd, 20.0);
}
