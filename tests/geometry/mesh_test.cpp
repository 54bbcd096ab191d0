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

TEST(ClosestPoint, SurfaceSamplesAreUniformByArea) {
  // A cube whose top face is split into many small triangles: per-vertex statistics are
  // dominated by the top, area-weighted ones give each face its sixth.
  Mesh m = cube();
  const int n = 20;
  const int base = static_cast<int>(m.vertices.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(static_cast<float>(i) / n, static_cast<float>(j) / n, 1.0f);
  m.triangles.erase(m.triangles.begin() + 2, m.triangles.begin() + 4);  // the coarse top face
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = base + j * (n + 1) + i;
      m.triangles.push_back({a, a + 1, a + n + 2});
      m.triangles.push_back({a, a + n + 2, a + n + 1});
    }
  const std::vector<Vec3f> s = sample_surface(m, 60000, 7);
  ASSERT_EQ(s.size(), 60000u);
  const auto top = std::count_if(s.begin(), s.end(), [](const Vec3f& p) { return p.z() > 1.0f - 1e-5f; });
  EXPECT_NEAR(static_cast<double>(top) / 60000.0, 1.0 / 6.0, 0.01);
  for (const Vec3f& p : s) ASSERT_TRUE((p.array() >= -1e-5f).all() && (p.array() <= 1.0f + 1e-5f).all());
  EXPECT_EQ(sample_surface(m, 100, 7), sample_surface(m, 100, 7));  // deterministic in the seed

  // Distance of the surface to a plane at z = 0: the area-weighted mean is the cube's mean
  // height over its surface, 0.5; over the vertices (most on the top) it is near 1.
  Mesh floor;
  floor.vertices = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_NEAR(distance_stats(point_distances(s, floor)).mean, 0.5, 0.01);
  EXPECT_GT(surface_distance(m, floor).mean, 0.9);
}

// The ray queries of the one BVH: inside/outside parity of a closed mesh holds for rays through
// the diagonal edges that two triangles of a face share and through a cube vertex, where a
// tolerant test counts the crossing twice; segments and first hits.
TEST(TriangleTreeRays, ParityThroughSharedEdgesAndVertices) {
  const Mesh m = cube();
  const TriangleTree tree(m);
  // From inside, along directions that pass exactly through a face diagonal (shared edge) or
  // a corner of the cube: one crossing.
  const Vec3f c(0.5f, 0.5f, 0.5f);
  for (const Vec3f& d : {Vec3f(0, 0, 1), Vec3f(0.5f, 0.5f, 0.5f), Vec3f(-0.5f, 0.5f, 0.5f), Vec3f(0.2f, 0.2f, 1.0f),
                         Vec3f(1.0f, 0.3f, 0.3f)})
    EXPECT_EQ(tree.ray_crossings(c, d) % 2, 1) << d.transpose();
  // From outside: even.
  for (const Vec3f& d : {Vec3f(0, 0, -1), Vec3f(-1.5f, -1.5f, -1.5f), Vec3f(-0.5f, -0.5f, -1.0f)})
    EXPECT_EQ(tree.ray_crossings(Vec3f(0.5f, 0.5f, 2.0f), d) % 2, 0) << d.transpose();
  EXPECT_EQ(tree.ray_crossings(Vec3f(1.5f, 1.5f, 1.5f), Vec3f(-1, -1, -1)) % 2, 0);
  // A ray along the face diagonal from (0,0,0) to (1,1,0) seen from above: through the shared
  // edge of the bottom face, counted once there and once at the top face.
  EXPECT_EQ(tree.ray_crossings(Vec3f(0.3f, 0.3f, -1.f), Vec3f(0, 0, 1)), 2);
  EXPECT_NEAR(tree.ray_first_hit(Vec3f(0.5f, 0.5f, -1.f), Vec3f(0, 0, 1)), 1.0f, 1e-6);
  EXPECT_TRUE(tree.segment_hits(Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0.5f, 0.5f, 3.f)));
  EXPECT_FALSE(tree.segment_hits(Vec3f(0.2f, 0.5f, 0.5f), Vec3f(0.8f, 0.5f, 0.5f)));
}

// The winding number counts how many closed parts enclose a point: two overlapping cubes
// enclose their common corner region twice (where the crossings' parity says outside).
TEST(TriangleTreeRays, WindingNumberOfOverlappingParts) {
  Mesh m = cube();
  const Mesh second = transformed(cube(), Eigen::Affine3f(Eigen::Translation3f(0.5f, 0.5f, 0.5f)).matrix());
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), second.vertices.begin(), second.vertices.end());
  for (const auto& t : second.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const TriangleTree tree(m);
  EXPECT_EQ(tree.winding_number(Vec3f(0.2f, 0.2f, 0.2f)), 1);
  EXPECT_EQ(tree.winding_number(Vec3f(0.75f, 0.75f, 0.75f)), 2);
  EXPECT_EQ(tree.winding_number(Vec3f(1.3f, 1.3f, 1.3f)), 1);
  EXPECT_EQ(tree.winding_number(Vec3f(2.f, 0.2f, 0.2f)), 0);
}

// A surface enclosed by another (a cube inside a cube, like the inside of a mouth) is not seen
// from outside; the enclosing one is.
TEST(TriangleTreeRays, SeenFromOutsideLeavesEnclosedSurfaceOut) {
  Mesh m = cube();
  const Mesh inner = transformed(cube(), (Eigen::Affine3f(Eigen::Translation3f(0.25f, 0.25f, 0.25f)) * Eigen::Scaling(0.5f)).matrix());
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), inner.vertices.begin(), inner.vertices.end());
  for (const auto& t : inner.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const std::vector<Vec3f> pts = {{0.5f, 0.5f, 0.f}, {1.f, 0.3f, 0.6f}, {0.5f, 0.5f, 0.25f}, {0.75f, 0.4f, 0.5f}};
  const std::vector<char> seen = seen_from_outside(m, pts);
  EXPECT_EQ(seen, (std::vector<char>{1, 1, 0, 0}));
}
