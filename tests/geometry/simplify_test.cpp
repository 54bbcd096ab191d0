#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>

#include <gtest/gtest.h>

#include "core/geometry/closest_point.hpp"
#include "core/geometry/iso_surface.hpp"
#include "core/geometry/simplify.hpp"
#include "core/util/error.hpp"

using namespace tt::geometry;

namespace {

/// Marching tetrahedra of `f` over the box [lo, hi] at `voxel`, polygonising only the cells
/// whose centre lies within two voxels of the surface (|f| is close to a distance).
Mesh iso_mesh(const std::function<float(const Eigen::Vector3f&)>& f, const Eigen::Vector3f& lo,
              const Eigen::Vector3f& hi, float voxel) {
  GridSpec spec;
  spec.origin = lo;
  spec.voxel = voxel;
  const Eigen::Vector3f n = (hi - lo) / voxel;
  spec.nx = static_cast<int>(std::ceil(n.x())) + 1;
  spec.ny = static_cast<int>(std::ceil(n.y())) + 1;
  spec.nz = static_cast<int>(std::ceil(n.z())) + 1;
  std::vector<std::int64_t> cells;
  for (int k = 0; k + 1 < spec.nz; ++k)
    for (int j = 0; j + 1 < spec.ny; ++j)
      for (int i = 0; i + 1 < spec.nx; ++i) {
        const Eigen::Vector3f c = spec.point(i, j, k) + Eigen::Vector3f::Constant(0.5f * voxel);
        if (std::abs(f(c)) < 2.f * voxel) cells.push_back(spec.index(i, j, k));
      }
  return extract_iso_surface(spec, cells, [&](int i, int j, int k) { return f(spec.point(i, j, k)); });
}

Mesh sphere(float voxel) {
  return iso_mesh([](const Eigen::Vector3f& p) { return p.norm() - 1.f; }, Eigen::Vector3f::Constant(-1.2f),
                  Eigen::Vector3f::Constant(1.2f), voxel);
}

void expect_closed_manifold(const Mesh& m, int components, long long euler) {
  const MeshTopology t = analyse_topology(m);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
  EXPECT_TRUE(t.oriented);
  EXPECT_EQ(t.nonmanifold_edges, 0);
  EXPECT_EQ(t.nonmanifold_vertices, 0);
  EXPECT_EQ(t.degenerate_triangles, 0);
  EXPECT_EQ(t.components, components);
  EXPECT_EQ(t.euler, euler);
}

}  // namespace

TEST(Simplify, SphereToTwoThousandTrianglesStaysAccurate) {
  const Mesh in = sphere(0.04f);
  ASSERT_GT(in.triangles.size(), 20000u);
  SimplifyOptions o;
  o.target_triangles = 2000;
  SimplifyStats st;
  const Mesh out = simplify(in, o, &st);
  std::printf("sphere %zu -> %zu triangles, %lld collapses, rejected topo %lld geo %lld, max err %.2e m\n",
              in.triangles.size(), out.triangles.size(), st.collapses, st.rejected_topology,
              st.rejected_geometry, st.max_error_m);
  EXPECT_LE(out.triangles.size(), 2000u);
  EXPECT_GE(out.triangles.size(), 1940u);  // within 3 % of the target
  EXPECT_EQ(static_cast<int>(out.triangles.size()), st.output_triangles);
  EXPECT_EQ(static_cast<int>(out.vertices.size()), st.output_vertices);
  expect_closed_manifold(out, 1, 2);
  // Compact: every vertex referenced.
  std::vector<char> used(out.vertices.size(), 0);
  for (const Tri& t : out.triangles)
    for (int v : t) used[v] = 1;
  for (char u : used) EXPECT_TRUE(u);
  // Close to the input surface both ways, and to the true sphere.
  const DistanceStats d_out = surface_distance(out, in);
  const DistanceStats d_in = surface_distance(in, out);
  std::printf("distance simplified->input mean %.2e max %.2e; input->simplified mean %.2e max %.2e m\n",
              d_out.mean, d_out.max, d_in.mean, d_in.max);
  EXPECT_LT(d_out.max, 0.01);
  EXPECT_LT(d_in.max, 0.02);
  EXPECT_LT(d_in.mean, 0.005);
  double radial = 0;
  for (const Vec3f& v : out.vertices) radial = std::max(radial, std::abs(double(v.norm()) - 1.0));
  EXPECT_LT(radial, 0.01);
  EXPECT_NEAR(signed_volume(out), signed_volume(in), 0.02 * signed_volume(in));  // orientation kept
  // No slivers left behind: the mean triangle quality is reasonable.
  double qsum = 0;
  for (const Tri& t : out.triangles) {
    const Vec3f a = out.vertices[t[0]], b = out.vertices[t[1]], c = out.vertices[t[2]];
    const float s = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
    qsum += 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / s;
  }
  std::printf("mean triangle quality %.3f\n", qsum / out.triangles.size());
  EXPECT_GT(qsum / out.triangles.size(), 0.6);
}

TEST(Simplify, TorusKeepsGenusOne) {
  const float R = 1.f, r = 0.3f;
  const Mesh in = iso_mesh(
      [&](const Eigen::Vector3f& p) {
        const float q = std::hypot(p.x(), p.y()) - R;
        return std::hypot(q, p.z()) - r;
      },
      Eigen::Vector3f(-1.4f, -1.4f, -0.4f), Eigen::Vector3f(1.4f, 1.4f, 0.4f), 0.04f);
  expect_closed_manifold(in, 1, 0);
  SimplifyOptions o;
  o.target_triangles = 600;
  const Mesh out = simplify(in, o);
  EXPECT_LE(out.triangles.size(), 600u);
  EXPECT_GE(out.triangles.size(), 580u);
  expect_closed_manifold(out, 1, 0);  // genus 1: V - E + F = 0
  EXPECT_LT(surface_distance(out, in).max, 0.03);
}

TEST(Simplify, LargeInputsGoThroughParallelSlabsAndStayManifold) {
  // Over 200k triangles the mesh is simplified in slabs first (seams locked, quadrics carried
  // into a last whole-mesh pass). Two interlocked tori cross every slab boundary; the result
  // keeps both components, genus 1 each, the colours, and the accuracy.
  auto torus = [](const Eigen::Vector3f& p, const Eigen::Vector3f& c, bool vertical) {
    const Eigen::Vector3f q = p - c;
    const float a = vertical ? std::hypot(q.x(), q.z()) - 0.6f : std::hypot(q.x(), q.y()) - 0.6f;
    return std::hypot(a, vertical ? q.y() : q.z()) - 0.15f;
  };
  auto f = [&](const Eigen::Vector3f& p) { return std::min(torus(p, {0, 0, 0}, false), torus(p, {0.6f, 0, 0}, true)); };
  Mesh in = iso_mesh(f, Eigen::Vector3f(-0.8f, -0.8f, -0.8f), Eigen::Vector3f(1.4f, 0.8f, 0.8f), 0.0065f);
  for (const Vec3f& v : in.vertices)
    in.colors.push_back({static_cast<std::uint8_t>(v.x() > 0.3f ? 255 : 0), 0, 0});
  ASSERT_GT(in.triangles.size(), 200000u);
  expect_closed_manifold(in, 2, 0);
  SimplifyOptions o;
  o.target_triangles = 30000;
  SimplifyStats st;
  const Mesh out = simplify(in, o, &st);
  EXPECT_EQ(st.passes, 2);
  EXPECT_LE(out.triangles.size(), 30000u);
  EXPECT_GE(out.triangles.size(), 29500u);
  expect_closed_manifold(out, 2, 0);
  ASSERT_EQ(out.colors.size(), out.vertices.size());
  int red_right = 0, red = 0;
  for (size_t i = 0; i < out.vertices.size(); ++i)
    if (out.colors[i][0] > 128) {
      ++red;
      red_right += out.vertices[i].x() > 0.25f;
    }
  EXPECT_GT(red, 1000);
  EXPECT_EQ(red_right, red);
  // The vertices stay on the surface (|f| approximates the distance; the input's own |f| is
  // largest where marching tetrahedra cut the crease between the tori), as in the one-pass case.
  float off_in = 0, off_out = 0;
  for (const Vec3f& v : in.vertices) off_in = std::max(off_in, std::abs(f(v)));
  for (const Vec3f& v : out.vertices) off_out = std::max(off_out, std::abs(f(v)));
  EXPECT_LT(off_out, off_in + 3e-4f);
  std::printf("slabs: largest |f| at an input vertex %.2e m, at a simplified vertex %.2e m\n", off_in, off_out);
}

TEST(Simplify, TwoTouchingBlobsStayManifold) {
  const Mesh in = iso_mesh(
      [](const Eigen::Vector3f& p) {
        const float a = (p - Eigen::Vector3f(-0.5f, 0, 0)).norm() - 0.5f;
        const float b = (p - Eigen::Vector3f(0.5f, 0, 0)).norm() - 0.5f;
        return std::min(a, b);
      },
      Eigen::Vector3f(-1.1f, -0.6f, -0.6f), Eigen::Vector3f(1.1f, 0.6f, 0.6f), 0.025f);
  const MeshTopology ti = analyse_topology(in);
  ASSERT_TRUE(ti.closed && ti.manifold);
  SimplifyOptions o;
  o.target_triangles = 800;
  const Mesh out = simplify(in, o);
  EXPECT_LE(out.triangles.size(), 800u);
  expect_closed_manifold(out, ti.components, ti.euler);
}

TEST(Simplify, MaxErrorStopsEarlyAndColoursAreCarried) {
  Mesh in = sphere(0.05f);
  for (const Vec3f& v : in.vertices) {
    const auto c = static_cast<std::uint8_t>(std::lround(127.5f * (v.z() + 1.f)));
    in.colors.push_back({c, c, 0});
  }
  SimplifyOptions o;
  o.target_triangles = 100;
  o.max_error_m = 1e-3;
  SimplifyStats st;
  const Mesh out = simplify(in, o, &st);
  EXPECT_GT(out.triangles.size(), 100u);  // the error bound, not the target, stopped it
  EXPECT_LT(out.triangles.size(), in.triangles.size() / 2);
  EXPECT_LE(st.max_error_m, 1e-3);
  EXPECT_GT(st.rejected_error, 0);
  expect_closed_manifold(out, 1, 2);
  ASSERT_EQ(out.colors.size(), out.vertices.size());
  for (size_t i = 0; i < out.vertices.size(); ++i)
    EXPECT_NEAR(out.colors[i][0], 127.5f * (out.vertices[i].z() + 1.f), 12.f);
  EXPECT_TRUE(out.uvs.empty());
}

TEST(Simplify, OpenMeshKeepsBoundaryAndBadInputThrows) {
  // A flat grid: boundary vertices stay, the interior collapses.
  Mesh g;
  const int n = 20;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) g.vertices.emplace_back(float(i), float(j), 0.f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      g.triangles.push_back({a, b, d});
      g.triangles.push_back({a, d, c});
    }
  SimplifyOptions o;
  o.target_triangles = 10;
  const Mesh out = simplify(g, o);
  const MeshTopology t = analyse_topology(out);
  EXPECT_EQ(t.boundary_edges, 4 * n);
  EXPECT_TRUE(t.manifold);
  EXPECT_EQ(t.components, 1);
  EXPECT_LT(out.triangles.size(), g.triangles.size());
  for (const Vec3f& v : out.vertices) EXPECT_FLOAT_EQ(v.z(), 0.f);

  g.triangles.push_back({0, 1, 9999});
  EXPECT_THROW(simplify(g, o), tt::InputError);
  o.target_triangles = -1;
  g.triangles.pop_back();
  EXPECT_THROW(simplify(g, o), tt::InputError);
}

TEST(Simplify, TimingSixHundredThousandTriangles) {
  // A body-sized blob (three blended ellipsoids, ~1.7 m tall) at a voxel giving ~600k triangles.
  auto f = [](const Eigen::Vector3f& p) {
    auto ell = [&](const Eigen::Vector3f& c, const Eigen::Vector3f& r) {
      return ((p - c).cwiseQuotient(r).norm() - 1.f) * r.minCoeff();
    };
    const float torso = ell({0, 0, 1.2f}, {0.18f, 0.12f, 0.35f});
    const float legs = ell({0, 0, 0.45f}, {0.15f, 0.1f, 0.45f});
    const float head = ell({0, 0, 1.65f}, {0.1f, 0.1f, 0.12f});
    return std::min({torso, legs, head});
  };
  const Mesh in = iso_mesh(f, Eigen::Vector3f(-0.3f, -0.3f, -0.1f), Eigen::Vector3f(0.3f, 0.3f, 1.9f), 0.0043f);
  const MeshTopology ti = analyse_topology(in);
  SimplifyOptions o;
  o.target_triangles = 40000;
  SimplifyStats st;
  timespec c0{}, c1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh out = simplify(in, o, &st);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
  const double cpu = double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec);
  std::printf("simplify %zu -> %zu triangles (%zu vertices): %.3f s wall, %.3f s CPU (calling thread), "
              "%lld collapses, %d pass(es), max err %.2e m, rejected topo %lld geo %lld\n",
              in.triangles.size(), out.triangles.size(), out.vertices.size(), secs, cpu, st.collapses,
              st.passes, st.max_error_m, st.rejected_topology, st.rejected_geometry);
  EXPECT_GT(in.triangles.size(), 550000u);
  EXPECT_LE(out.triangles.size(), 40000u);
  EXPECT_GE(out.triangles.size(), 39000u);
  expect_closed_manifold(out, ti.components, ti.euler);
  // |f| approximates the distance to the blob; marching tetrahedra already cut its creases
  // (the input's own |f|), so the simplified vertices are compared with that.
  float off_in = 0, off_out = 0;
  for (const Vec3f& v : in.vertices) off_in = std::max(off_in, std::abs(f(v)));
  for (const Vec3f& v : out.vertices) off_out = std::max(off_out, std::abs(f(v)));
  std::printf("largest |f| at an input vertex %.2e m, at a simplified vertex %.2e m\n", off_in, off_out);
  EXPECT_LT(off_out, off_in + 3e-4f);
}
