#pragma once
// Texel -> surface map of an atlas: for every texel whose centre lies inside a triangle (or
// within `border_px` of one, the chart's border ring), the triangle and barycentric
// coordinates of the nearest surface point. Baking through this ring makes bilinear sampling
// at chart edges read true surface colours instead of background.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/texture/uv_atlas.hpp"

namespace tt::texture {

struct AtlasRaster {
  int size = 0;
  std::vector<int> texel;                 // covered texel index y * size + x
  std::vector<int> triangle;              // per covered texel
  std::vector<Eigen::Vector3f> bary;      // per covered texel, sums to 1, all >= 0
  std::vector<std::uint8_t> inside;       // 1: centre inside the triangle, 0: border ring
  std::vector<int> index_of;              // size * size: covered index or -1

  size_t count() const { return texel.size(); }
};

/// Rasterises every chart into its own rectangle (in parallel; results do not depend on the
/// thread count). The ring is clipped to each chart's rectangle (gutter included).
AtlasRaster rasterize_atlas(const UvAtlas& atlas, float border_px = 1.5f);

}  // namespace tt::texture
