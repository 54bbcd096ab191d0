// UV atlas: charts, packing without overlaps, gutters, seam duplication, distortion.
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/texture/atlas_raster.hpp"
#include "core/texture/uv_atlas.hpp"
#include "core/util/error.hpp"
#include "tests/texture/textured_fixture.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

const body::SkinnedModel& model() {
  static const body::SkinnedModel m = test::fixture_model(0.015);
  return m;
}

/// Texel centres strictly inside more than one triangle (a real overlap, not a shared edge).
int overlapping_texels(const texture::UvAtlas& a) {
  const int S = a.texture_size;
  std::vector<std::uint8_t> hits(static_cast<size_t>(S) * S, 0);
  int overlaps = 0;
  for (const auto& t : a.triangles) {
    const Eigen::Vector2f p0 = a.uvs[t[0]] * S, p1 = a.uvs[t[1]] * S, p2 = a.uvs[t[2]] * S;
    const float area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    if (std::abs(area) < 1e-9f) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p0.x(), p1.x(), p2.x()}))));
    const int x1 = std::min(S - 1, static_cast<int>(std::ceil(std::max({p0.x(), p1.x(), p2.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p0.y(), p1.y(), p2.y()}))));
    const int y1 = std::min(S - 1, static_cast<int>(std::ceil(std::max({p0.y(), p1.y(), p2.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2f q(x + 0.5f, y + 0.5f);
        auto edge = [&](const Eigen::Vector2f& a0, const Eigen::Vector2f& b0) {
          return ((b0 - a0).x() * (q - a0).y() - (b0 - a0).y() * (q - a0).x()) / area;
        };
        const float e = 1e-4f;
        if (edge(p1, p2) > e && edge(p2, p0) > e && edge(p0, p1) > e) {
          auto& h = hits[static_cast<size_t>(y) * S + x];
          if (h) ++overlaps;
          h = 1;
        }
      }
  }
  return overlaps;
}

}  // namespace

TEST(UvAtlas, ChartsArePackedWithoutOverlapsAndWithGutters) {
  const auto& m = model();
  const int nf = static_cast<int>(m.rest.triangles.size());
  ASSERT_GT(nf, 15000);
  texture::AtlasOptions opt;
  opt.texture_size = 1024;
  const auto t0 = std::chrono::steady_clock::now();
  const auto atlas = texture::build_uv_atlas(m.rest, opt);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto dist = texture::measure_distortion(m.rest, atlas);
  std::printf("atlas: %d triangles -> %d charts (%d LSCM), %d vertices (from %zu), fill %.1f%%, %.0f texels/m, "
              "stretch mean %.3f p95 %.3f, flipped %d, %.2f s\n",
              nf, atlas.chart_count, atlas.lscm_charts, atlas.vertex_count(), m.rest.vertices.size(), 100 * atlas.fill_ratio,
              atlas.texels_per_metre, dist.mean_stretch, dist.p95_stretch, dist.flipped_triangles, secs);

  ASSERT_EQ(atlas.triangles.size(), m.rest.triangles.size());
  ASSERT_EQ(atlas.uvs.size(), atlas.source_vertex.size());
  EXPECT_GE(atlas.vertex_count(), static_cast<int>(m.rest.vertices.size()));  // seams duplicated
  EXPECT_LT(atlas.vertex_count(), 1.3 * m.rest.vertices.size());            // but not too many
  EXPECT_LT(atlas.chart_count, 200);
  EXPECT_GT(atlas.fill_ratio, 0.3);
  EXPECT_LT(dist.mean_stretch, 1.25);
  EXPECT_LT(dist.flipped_triangles, nf / 1000 + 1);
  EXPECT_EQ(overlapping_texels(atlas), 0);

  // Every triangle maps to the same source vertices; each atlas vertex belongs to one chart and
  // lies inside its chart's rectangle, at least the gutter away from its edges.
  std::vector<int> chart_of_vertex(atlas.vertex_count(), -1);
  for (int f = 0; f < nf; ++f) {
    const int c = atlas.chart_of_triangle[f];
    for (int j = 0; j < 3; ++j) {
      const int v = atlas.triangles[f][j];
      EXPECT_EQ(atlas.source_vertex[v], m.rest.triangles[f][j]);
      if (chart_of_vertex[v] < 0) chart_of_vertex[v] = c;
      EXPECT_EQ(chart_of_vertex[v], c);
    }
  }
  const float S = static_cast<float>(atlas.texture_size);
  int outside = 0;
  for (int v = 0; v < atlas.vertex_count(); ++v) {
    const auto& r = atlas.chart_rect[chart_of_vertex[v]];
    const Eigen::Vector2f p = atlas.uvs[v] * S;
    if (p.x() < r[0] + opt.gutter_px || p.y() < r[1] + opt.gutter_px || p.x() > r[0] + r[2] - opt.gutter_px ||
        p.y() > r[1] + r[3] - opt.gutter_px)
      ++outside;
  }
  EXPECT_EQ(outside, 0);
  for (size_t a = 0; a < atlas.chart_rect.size(); ++a) {
    const auto& r = atlas.chart_rect[a];
    EXPECT_GE(r[0], 0);
    EXPECT_GE(r[1], 0);
    EXPECT_LE(r[0] + r[2], atlas.texture_size);
    EXPECT_LE(r[1] + r[3], atlas.texture_size);
    for (size_t b = a + 1; b < atlas.chart_rect.size(); ++b) {
      const auto& q = atlas.chart_rect[b];
      const bool disjoint = r[0] + r[2] <= q[0] || q[0] + q[2] <= r[0] || r[1] + r[3] <= q[1] || q[1] + q[3] <= r[1];
      EXPECT_TRUE(disjoint) << "charts " << a << " and " << b;
    }
  }

  // The duplicated mesh keeps positions; the texel map covers the charts plus a border ring.
  const auto dm = texture::atlas_mesh(m.rest, atlas);
  ASSERT_EQ(dm.vertices.size(), atlas.uvs.size());
  for (int v = 0; v < atlas.vertex_count(); v += 97) EXPECT_EQ(dm.vertices[v], m.rest.vertices[atlas.source_vertex[v]]);
  const auto raster = texture::rasterize_atlas(atlas, 1.5f);
  size_t inside = 0;
  for (auto in : raster.inside) inside += in;
  EXPECT_NEAR(static_cast<double>(inside) / (S * S), atlas.fill_ratio, 0.03);
  EXPECT_GT(raster.count(), inside);
}

TEST(UvAtlas, PlanarOnlyAndSmallAtlasStillValid) {
  texture::AtlasOptions opt;
  opt.texture_size = 256;
  opt.gutter_px = 2;
  opt.conformal = false;
  const auto small = test::fixture_model(0.04);
  const auto atlas = texture::build_uv_atlas(small.rest, opt);
  EXPECT_EQ(atlas.lscm_charts, 0);
  EXPECT_EQ(overlapping_texels(atlas), 0);
  const auto d = texture::measure_distortion(small.rest, atlas);
  std::printf("planar atlas: %zu triangles, %d charts, stretch mean %.3f, flipped %d\n", small.rest.triangles.size(),
              atlas.chart_count, d.mean_stretch, d.flipped_triangles);
}

TEST(UvAtlas, BadInputIsReported) {
  EXPECT_THROW(texture::build_uv_atlas(geometry::Mesh{}), InputError);
  texture::AtlasOptions opt;
  opt.texture_size = 4;
  EXPECT_THROW(texture::build_uv_atlas(model().rest, opt), InputError);
}
