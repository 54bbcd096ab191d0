#include "core/texture/atlas_raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/util/parallel.hpp"

namespace tt::texture {

namespace {

struct Entry {
  float dist = std::numeric_limits<float>::infinity();
  int tri = -1;
  Eigen::Vector3f bary = Eigen::Vector3f::Zero();
};

/// Nearest point of segment ab to p: parameter t in [0, 1] and squared distance.
inline float segment_closest(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b, float& t) {
  const Eigen::Vector2f ab = b - a;
  const float l2 = ab.squaredNorm();
  t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.f, 1.f) : 0.f;
  return (a + t * ab - p).squaredNorm();
}

}  // namespace

AtlasRaster rasterize_atlas(const UvAtlas& atlas, float border_px) {
  AtlasRaster r;
  const int S = atlas.texture_size;
  r.size = S;
  r.index_of.assign(static_cast<size_t>(S) * S, -1);
  const float border = std::max(0.f, border_px);

  std::vector<std::vector<int>> faces(atlas.chart_count);
  for (size_t f = 0; f < atlas.triangles.size(); ++f) faces[atlas.chart_of_triangle[f]].push_back(static_cast<int>(f));
  std::vector<std::vector<std::pair<int, Entry>>> found(atlas.chart_count);  // texel, entry

  parallel_for(0, static_cast<size_t>(atlas.chart_count), [&](size_t c) {
    const auto& rc = atlas.chart_rect[c];
    const int x0 = rc[0], y0 = rc[1], w = rc[2], h = rc[3];
    std::vector<Entry> buf(static_cast<size_t>(w) * h);
    for (int f : faces[c]) {
      const auto& t = atlas.triangles[f];
      const Eigen::Vector2f p[3] = {atlas.uvs[t[0]] * static_cast<float>(S), atlas.uvs[t[1]] * static_cast<float>(S),
                                    atlas.uvs[t[2]] * static_cast<float>(S)};
      const float area2 = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
      const float lo_x = std::min({p[0].x(), p[1].x(), p[2].x()}) - border, hi_x = std::max({p[0].x(), p[1].x(), p[2].x()}) + border;
      const float lo_y = std::min({p[0].y(), p[1].y(), p[2].y()}) - border, hi_y = std::max({p[0].y(), p[1].y(), p[2].y()}) + border;
      const int ix0 = std::max(x0, static_cast<int>(std::floor(lo_x - 0.5f))), ix1 = std::min(x0 + w - 1, static_cast<int>(std::ceil(hi_x - 0.5f)));
      const int iy0 = std::max(y0, static_cast<int>(std::floor(lo_y - 0.5f))), iy1 = std::min(y0 + h - 1, static_cast<int>(std::ceil(hi_y - 0.5f)));
      for (int y = iy0; y <= iy1; ++y)
        for (int x = ix0; x <= ix1; ++x) {
          const Eigen::Vector2f q(x + 0.5f, y + 0.5f);
          Entry& e = buf[static_cast<size_t>(y - y0) * w + (x - x0)];
          if (e.dist == 0.f) continue;
          Eigen::Vector3f b = Eigen::Vector3f::Zero();
          bool in = false;
          if (std::abs(area2) > 1e-12f) {
            auto edge = [&](int i, int j) { return (p[j] - p[i]).x() * (q - p[i]).y() - (p[j] - p[i]).y() * (q - p[i]).x(); };
            b = Eigen::Vector3f(edge(1, 2), edge(2, 0), edge(0, 1)) / area2;
            in = b.minCoeff() >= 0.f;
          }
          if (in) {
            e = Entry{0.f, f, b};
            continue;
          }
          float best = std::numeric_limits<float>::infinity();
          Eigen::Vector3f bb = Eigen::Vector3f::Zero();
          for (int i = 0; i < 3; ++i) {
            float s;
            const float d2 = segment_closest(q, p[i], p[(i + 1) % 3], s);
            if (d2 < best) {
              best = d2;
              bb = Eigen::Vector3f::Zero();
              bb[i] = 1 - s;
              bb[(i + 1) % 3] = s;
            }
          }
          const float d = std::sqrt(best);
          if (d <= border && d < e.dist) e = Entry{d, f, bb};
        }
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Entry& e = buf[static_cast<size_t>(y) * w + x];
        if (e.tri >= 0) found[c].emplace_back((y0 + y) * S + (x0 + x), e);
      }
  });
  for (int c = 0; c < atlas.chart_count; ++c)
    for (const auto& [texel, e] : found[c]) {
      if (r.index_of[texel] >= 0) continue;  // cannot happen with disjoint rectangles
      r.index_of[texel] = static_cast<int>(r.texel.size());
      r.texel.push_back(texel);
      r.triangle.push_back(e.tri);
      r.bary.push_back(e.bary);
      r.inside.push_back(e.dist == 0.f ? 1 : 0);
    }
  return r;
}

}  // namespace tt::texture
