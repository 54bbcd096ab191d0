// Skinned carving (refine::skinned_carve): the visual hull of a body loses next to nothing,
// volume stuck onto it where no silhouette agrees is carved away, and the carving poses every
// point by the model's skinning at the tracked poses (a turntable turn given as the root bone's
// rotation instead of the table's carves the same; the opposite turn carves the body away).
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/closest_point.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/util/error.hpp"
#include "core/refine/skinned_carve.hpp"
#include "tests/refine/refine_scene.hpp"

using namespace tt;
using namespace tt::test;

namespace {

struct CarveScene : RefineScene {
  geometry::Mesh hull;  // the model's rest mesh too
};

/// turn_by_bone: the frames' turntable rotation is moved into the root bone's rz (the table
/// stands still) with this sign; 0 keeps the turntable and a bone without freedoms.
CarveScene make_scene(int turn_by_bone) {
  CarveScene s;
  static_cast<RefineScene&>(s) = make_refine_scene();
  s.hull = scene_hull(s);
  std::vector<body::Dof> dofs;
  if (turn_by_bone != 0) dofs.push_back({body::DofType::kRotation, 2});
  set_rigid_model(s, s.hull, dofs);
  if (turn_by_bone != 0)
    for (size_t t = 0; t < s.cap.frames.size(); ++t) {
      // The table's turn at frame t is a rotation of 12 t degrees about z.
      s.cap.frames[t].table_to_world.setIdentity();
      s.poses[t](0) = turn_by_bone * 12.0 * static_cast<double>(t);
    }
  return s;
}

refine::SkinnedCarveOptions options() {
  refine::SkinnedCarveOptions o;
  o.voxel_m = 0.008;
  return o;
}

double volume(const geometry::Mesh& m) { return std::abs(geometry::signed_volume(m)); }

void expect_closed_single(const geometry::Mesh& m) {
  const auto topo = geometry::analyse_topology(m);
  EXPECT_TRUE(topo.closed);
  EXPECT_TRUE(topo.manifold);
  std::vector<int> comp;
  EXPECT_EQ(geometry::connected_components(m, comp), 1);
}

}  // namespace

TEST(SkinnedCarve, KeepsTheVisualHullOfARigidBody) {
  const CarveScene s = make_scene(0);
  const refine::SkinnedCarveResult r = refine::skinned_carve(s.hull, s.model, s.poses, s.cap, s.sils, options(), {});
  std::printf("[carve] hull %.4f m^3 -> %.4f m^3, %lld of %lld voxels carved, %.2f s\n", volume(s.hull), volume(r.mesh),
              r.carved_voxels, r.inside_voxels, r.seconds);
  EXPECT_GT(r.inside_voxels, 10000);
  EXPECT_LT(r.carved_voxels, r.inside_voxels / 50);
  EXPECT_NEAR(volume(r.mesh), volume(s.hull), 0.03 * volume(s.hull));
  expect_closed_single(r.mesh);
}

TEST(SkinnedCarve, CarvesVolumeNoSilhouetteAgreesWith) {
  const CarveScene s = make_scene(0);
  // A closed box stuck onto the body's front at chest height, 25 cm long.
  geometry::Mesh stuck = s.hull;
  const int base = static_cast<int>(stuck.vertices.size());
  const geometry::Vec3f lo(-0.05f, -0.35f, 1.15f), hi(0.05f, -0.05f, 1.25f);
  for (int q = 0; q < 8; ++q)
    stuck.vertices.emplace_back((q & 1) ? hi.x() : lo.x(), (q & 2) ? hi.y() : lo.y(), (q & 4) ? hi.z() : lo.z());
  // Counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : quads) {
    stuck.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    stuck.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
  // The model (whose weights the points take) is the body's; the box is new volume of the hull.
  const refine::SkinnedCarveResult r = refine::skinned_carve(stuck, s.model, s.poses, s.cap, s.sils, options(), {});
  // The box reached 30 cm in front of the body's axis; what is left lies on the hull.
  const geometry::TriangleTree tree(s.hull);
  double worst = 0;
  for (const auto& v : r.mesh.vertices) worst = std::max(worst, static_cast<double>(tree.distance(v)));
  float front = 0;
  for (const auto& v : r.mesh.vertices) front = std::min(front, v.y());
  float hull_front = 0;
  for (const auto& v : s.hull.vertices) hull_front = std::min(hull_front, v.y());
  std::printf("[carve] box: %lld voxels carved, result within %.1f mm of the hull, front %.3f m (hull %.3f m)\n",
              r.carved_voxels, 1000 * worst, front, hull_front);
  EXPECT_GT(r.carved_voxels, 1000);
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(front, hull_front - 0.02f);
  EXPECT_NEAR(volume(r.mesh), volume(s.hull), 0.04 * volume(s.hull));
  expect_closed_single(r.mesh);
}

TEST(SkinnedCarve, PosesEveryPointByTheSkinning) {
  // The turn as the root bone's rotation: the same carving as the turntable's.
  const CarveScene same = make_scene(+1);
  const refine::SkinnedCarveResult r = refine::skinned_carve(same.hull, same.model, same.poses, same.cap, same.sils, options(), {});
  EXPECT_LT(r.carved_voxels, r.inside_voxels / 50);
  EXPECT_NEAR(volume(r.mesh), volume(same.hull), 0.03 * volume(same.hull));
  // The opposite turn poses the body wrongly in every frame but the first: most of it goes.
  const CarveScene wrong = make_scene(-1);
  const refine::SkinnedCarveResult w = refine::skinned_carve(wrong.hull, wrong.model, wrong.poses, wrong.cap, wrong.sils, options(), {});
  std::printf("[carve] turn by the bone: %lld carved; opposite turn: %lld of %lld carved\n", r.carved_voxels,
              w.carved_voxels, w.inside_voxels);
  EXPECT_GT(w.carved_voxels, w.inside_voxels / 5);
  EXPECT_LT(volume(w.mesh), 0.8 * volume(same.hull));
}

TEST(SkinnedCarve, ChecksItsInputAndStops) {
  const CarveScene s = make_scene(0);
  EXPECT_THROW(refine::skinned_carve(s.hull, s.model, {}, s.cap, s.sils, options(), {}), std::invalid_argument);
  EXPECT_THROW(refine::skinned_carve(geometry::Mesh{}, s.model, s.poses, s.cap, s.sils, options(), {}), InputError);
  std::stop_source stop;
  stop.request_stop();
  JobContext ctx;
  ctx.stop = stop.get_token();
  EXPECT_THROW(refine::skinned_carve(s.hull, s.model, s.poses, s.cap, s.sils, options(), ctx), Cancelled);
}
