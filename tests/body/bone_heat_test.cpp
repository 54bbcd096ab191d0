// Bone heat weights: a hand-checkable tube, islands, bad input, and the MakeHuman acceptance.
#include <chrono>
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/body/bone_heat.hpp"
#include "core/body/rigged_body.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"
#include "tests/test_support.hpp"

using namespace tt::body;
using tt::geometry::Mesh;
using tt::geometry::Vec3f;

namespace {

// A closed tube along x from x0 to x1 (radius r), capped; rings every `dx`.
Mesh tube(float x0, float x1, float r, int rings, int sides, float y = 0) {
  Mesh m;
  for (int i = 0; i < rings; ++i) {
    const float x = x0 + (x1 - x0) * i / (rings - 1);
    for (int j = 0; j < sides; ++j) {
      const float a = 2.f * static_cast<float>(M_PI) * j / sides;
      m.vertices.emplace_back(x, y + r * std::cos(a), r * std::sin(a));
    }
  }
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < sides; ++j) {
      const int a = i * sides + j, b = i * sides + (j + 1) % sides, c = a + sides, d = b + sides;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(x0, y, 0.f);
  const int c1 = c0 + 1;
  m.vertices.emplace_back(x1, y, 0.f);
  const int last = (rings - 1) * sides;
  for (int j = 0; j < sides; ++j) {
    m.triangles.push_back({c0, (j + 1) % sides, j});
    m.triangles.push_back({c1, last + j, last + (j + 1) % sides});
  }
  return m;
}

void append(Mesh& a, const Mesh& b) {
  const int off = static_cast<int>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
}

using Segs = std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>;

void expect_normalised(const SkinWeights& w) {
  for (size_t k = 0; k < w.size(); ++k) {
    float s = 0;
    for (int i = 0; i < kMaxInfluences; ++i) {
      s += w.weight[k][i];
      EXPECT_GE(w.weight[k][i], 0.f);
      if (w.bone[k][i] < 0) {
        EXPECT_EQ(w.weight[k][i], 0.f);
      }
    }
    ASSERT_NEAR(s, 1.f, 1e-6f) << "vertex " << k;
  }
}

}  // namespace

TEST(BoneHeat, TubeWithTwoBones) {
  const Mesh m = tube(0.f, 2.f, 0.2f, 41, 16);
  const Segs bones = {{{0.05, 0, 0}, {1, 0, 0}}, {{1, 0, 0}, {1.95, 0, 0}}};
  const auto r = bone_heat_weights(m, bones, {"upper", "lower"});
  expect_normalised(r.weights);
  EXPECT_EQ(r.report.components, 1);
  EXPECT_EQ(r.report.islands_attached, 0);
  EXPECT_TRUE(r.report.bones_seen_by_no_vertex.empty());
  for (size_t k = 0; k < m.vertices.size(); ++k) {
    const float x = m.vertices[k].x();
    if (x < 0.7f) {
      EXPECT_GT(r.weights.of(k, 0), 0.9f) << x;
    }
    if (x > 1.3f) {
      EXPECT_GT(r.weights.of(k, 1), 0.9f) << x;
    }
    if (std::abs(x - 1.f) < 0.01f) {
      EXPECT_NEAR(r.weights.of(k, 0), 0.5f, 0.1f);  // symmetric joint
    }
  }
  // Smooth across the joint: the weight of "lower" rises monotonically along x on one line.
  float prev = -1;
  for (size_t k = 0; k < 41 * 16; k += 16) {
    EXPECT_GE(r.weights.of(k, 1), prev - 1e-4f);
    prev = r.weights.of(k, 1);
  }
}

TEST(BoneHeat, IslandAttachedAndReported) {
  Mesh m = tube(0.f, 2.f, 0.2f, 21, 12);
  append(m, tube(0.f, 0.5f, 0.1f, 6, 8, 3.f));  // a detached piece far from all bones' sight
  const Segs bones = {{{0.05, 0, 0}, {1, 0, 0}}, {{1, 0, 0}, {1.95, 0, 0}}};
  const auto r = bone_heat_weights(m, bones, {"upper", "lower"});
  expect_normalised(r.weights);
  EXPECT_EQ(r.report.components, 2);
  EXPECT_EQ(r.report.islands_attached, 1);
  // The island's vertices see the bones only through the big tube: they get the nearest bone.
  const size_t first_island = 21 * 12 + 2;
  for (size_t k = first_island; k < m.vertices.size(); ++k) EXPECT_GT(r.weights.of(k, 0), 0.99f);
  EXPECT_FALSE(r.report.warnings.empty());
}

TEST(BoneHeat, NoVertexInReachIsAnError) {
  // A bone outside the body: the surface faces away from it everywhere it could be seen from.
  const Mesh m = tube(0.f, 1.f, 0.2f, 11, 8);
  try {
    bone_heat_weights(m, Segs{{{0.4, 3, 0}, {0.6, 3, 0}}, {{0.4, -3, 0}, {0.6, -3, 0}}}, {"far_l", "far_r"});
    FAIL() << "expected InputError";
  } catch (const tt::InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("within reach of any bone (far_l, far_r)"));
  }
  EXPECT_THROW(bone_heat_weights(m, Segs{}, {}), tt::InputError);
  EXPECT_THROW(bone_heat_weights(Mesh{}, Segs{{{0, 0, 0}, {1, 0, 0}}}, {"b"}), tt::InputError);
}

TEST(BoneHeat, MakeHumanAgreesWithArtistWeights) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  const auto t_load = std::chrono::steady_clock::now();
  const RiggedBody body = load_makehuman(MakeHumanFiles::in(tt::test::shared_data() / "makehuman"));
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_load).count();
  const Skeleton& rig = body.model.skeleton;
  ASSERT_EQ(rig.bone_count(), 31);
  std::vector<std::string> names;
  for (const auto& b : rig.bones) names.push_back(b.name);
  auto agreement = [&](const SkinWeights& w) {
    size_t same = 0;
    for (size_t k = 0; k < w.size(); ++k) same += w.bone[k][0] == body.strongest_bone[k];
    return static_cast<double>(same) / static_cast<double>(w.size());
  };
  // The cmu_mb bones as the MakeHuman bones they stand for (one "fingers" bone = all phalanges).
  auto t0 = std::chrono::steady_clock::now();
  const auto r = bone_heat_weights_multi(body.model.rest, body.reference_segments, names);
  const double heat_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_normalised(r.weights);
  const double frac = agreement(r.weights);
  // The cmu_mb bones as single segments head -> tail (fingers, toes and jaw are not covered).
  t0 = std::chrono::steady_clock::now();
  const auto r1 = bone_heat_weights(body.model.rest, rig, rig.zero_pose());
  const double heat1_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_normalised(r1.weights);
  std::printf("bone heat, MakeHuman body (%zu vertices, cmu_mb rig, %d bones, %d threads; load %.2f s):\n"
              "  bones as their MakeHuman reference segments: %.1f%% same strongest bone as the artist weights, "
              "%.2f s (visibility %.2f, factor %.2f, solves %.2f), no visible bone %d (%d outside, %d occluded), "
              "zero-sum %d\n"
              "  bones as single head-tail segments:          %.1f%% same strongest bone, %.2f s\n",
              r.weights.size(), rig.bone_count(), tt::worker_count(), load_s, 100.0 * frac, heat_s,
              r.report.seconds_visibility, r.report.seconds_factor, r.report.seconds_solve,
              r.report.vertices_without_visible_bone, r.report.vertices_bone_outside, r.report.vertices_bone_occluded,
              r.report.zero_sum_vertices, 100.0 * agreement(r1.weights), heat1_s);
  for (const auto& w : r.report.warnings) std::printf("  %s\n", w.c_str());
  EXPECT_GE(frac, 0.85);
  EXPECT_EQ(r.report.components, 1);
  EXPECT_EQ(r.report.islands_attached, 0);
}
