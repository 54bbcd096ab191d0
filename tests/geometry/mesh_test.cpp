#include <gtest/gtest.h>

#include "core/geometry/mesh.hpp"
#include "core/geometry/ply_io.hpp"
#include "tests/test_support.hpp"

using namespace tt::geometry;

namespace {
Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}
}  // namespace

TEST(Mesh, CubeTopology) {
  const Mesh m = cube();
  const MeshTopology t = analyse_topology(m);
  EXPECT_EQ(t.components, 1);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
  EXPECT_EQ(t.euler, 2);
  EXPECT_NEAR(signed_volume(m), 1.0, 1e-9);
}

TEST(Mesh, OpenAndNonManifold) {
  Mesh m = cube();
  m.triangles.pop_back();
  auto t = analyse_topology(m);
  EXPECT_FALSE(t.closed);
  EXPECT_EQ(t.boundary_edges, 3);
  // Two cubes sharing one vertex: non-manifold vertex.
  Mesh two = cube();
  const Mesh b = cube();
  const int off = 8;
  for (auto v : b.vertices) two.vertices.push_back(v + Vec3f(1, 1, 1));
  for (auto tr : b.triangles) two.triangles.push_back({tr[0] + off, tr[1] + off, tr[2] + off});
  // Weld vertex 7 of the first to vertex 0 of the second.
  for (auto& tr : two.triangles)
    for (auto& i : tr)
      if (i == off) i = 7;
  t = analyse_topology(two);
  EXPECT_EQ(t.nonmanifold_vertices, 1);
  EXPECT_FALSE(t.manifold);
}

TEST(Mesh, PlyRoundTripAndComponents) {
  tt::test::TempDir d;
  Mesh m = cube();
  m.colors.assign(8, {10, 20, 30});
  write_ply(d / "c.ply", m);
  const Mesh r = read_ply(d / "c.ply");
  ASSERT_EQ(r.vertices.size(), 8u);
  ASSERT_EQ(r.triangles.size(), 12u);
  EXPECT_EQ(r.colors[3][1], 20);
  EXPECT_EQ(r.triangles[5], m.triangles[5]);
  Mesh two = m;
  for (auto v : m.vertices) two.vertices.push_back(v + Vec3f(3, 0, 0));
  two.colors.clear();
  for (auto tr : m.triangles) two.triangles.push_back({tr[0] + 8, tr[1] + 8, tr[2] + 8});
  std::vector<int> comp;
  EXPECT_EQ(connected_components(two, comp), 2);
  EXPECT_EQ(largest_component(two).vertices.size(), 8u);
}

#include "core/geometry/closest_point.hpp"

TEST(ClosestPoint, DistancesToCube) {
  const Mesh m = cube();
  const TriangleTree tree(m);
  EXPECT_NEAR(tree.distance(Vec3f(0.5f, 0.5f, 2.0f)), 1.0f, 1e-6);
  EXPECT_NEAR(tree.distance(Vec3f(0.5f, 0.5f, 0.5f)), 0.5f, 1e-6);
  EXPECT_NEAR(tree.distance(Vec3f(2.0f, 2.0f, 0.5f)), std::sqrt(2.0f), 1e-6);
  Mesh shifted = m;
  for (auto& v : shifted.vertices) v.z() += 0.1f;
  const DistanceStats s = surface_distance(shifted, m);
  EXPECT_GT(s.mean, 0.0);
  EXPECT_LE(s.max, 0.1 + 1e-6);
}
