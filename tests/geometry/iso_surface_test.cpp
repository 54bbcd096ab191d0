#include <cmath>

#include <gtest/gtest.h>

#include "core/geometry/iso_surface.hpp"

using namespace tt::geometry;

TEST(IsoSurface, SphereIsClosedManifoldAndAccurate) {
  ScalarGrid g;
  g.spec.origin = Eigen::Vector3f(-1.2f, -1.2f, -1.2f);
  g.spec.voxel = 0.1f;
  g.spec.nx = g.spec.ny = g.spec.nz = 25;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 25; ++j)
      for (int i = 0; i < 25; ++i) g.values.push_back(g.spec.point(i, j, k).norm() - 1.0f);
  const Mesh m = extract_iso_surface(g);
  const MeshTopology t = analyse_topology(m);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler, 2);
  double err = 0;
  for (const auto& v : m.vertices) err = std::max(err, std::abs(static_cast<double>(v.norm()) - 1.0));
  EXPECT_LT(err, 0.02);
  EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * M_PI, 0.05);  // outward orientation
}

TEST(IsoSurface, TwoTouchingBlobsStayManifold) {
  ScalarGrid g;
  g.spec.origin = Eigen::Vector3f(-2, -1, -1);
  g.spec.voxel = 0.05f;
  g.spec.nx = 81; g.spec.ny = 41; g.spec.nz = 41;
  for (int k = 0; k < g.spec.nz; ++k)
    for (int j = 0; j < g.spec.ny; ++j)
      for (int i = 0; i < g.spec.nx; ++i) {
        const Eigen::Vector3f p = g.spec.point(i, j, k);
        const float a = (p - Eigen::Vector3f(-0.5f, 0, 0)).norm() - 0.5f;
        const float b = (p - Eigen::Vector3f(0.5f, 0, 0)).norm() - 0.5f;
        g.values.push_back(std::min(a, b));
      }
  const MeshTopology t = analyse_topology(extract_iso_surface(g));
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
}
