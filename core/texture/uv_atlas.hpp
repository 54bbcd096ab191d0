#pragma once
// A UV atlas for a closed triangle mesh (the refined model): charts grown by normal-direction
// clustering (six axis directions, smoothed labels, small fragments merged), each chart unfolded
// by least-squares conformal maps (LSCM, Eigen sparse Cholesky; planar projection when LSCM
// folds), scaled to its true 3D area, rotated to its minimal bounding rectangle and shelf-packed
// into a square atlas with a gutter of empty texels around every chart. Vertices on chart seams
// are duplicated, so every atlas vertex has exactly one UV (what glTF needs).
//
// UV convention (glTF): (0, 0) is the top-left corner of the image, u to the right, v down;
// texel (x, y) (column, row of the cv::Mat) covers [x, x+1] x [y, y+1] / size.
#include <array>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace tt::texture {

struct AtlasOptions {
  int texture_size = 1024;      // the atlas is texture_size x texture_size texels
  int gutter_px = 4;            // empty texels kept on every side of a chart
  int min_chart_triangles = 24; // smaller fragments are merged into a neighbouring chart
  int normal_smoothing = 3;     // rounds of neighbour averaging of face normals before labelling
  bool conformal = true;        // LSCM per chart (false: planar projection only)
};

struct UvAtlas {
  int texture_size = 0;
  std::vector<int> source_vertex;        // atlas vertex -> vertex of the input mesh
  std::vector<geometry::Vec2f> uvs;      // one per atlas vertex, in [0, 1]^2
  std::vector<geometry::Tri> triangles;  // input triangle f -> atlas vertices (same order)
  std::vector<int> chart_of_triangle;
  int chart_count = 0;
  std::vector<std::array<int, 4>> chart_rect;  // x, y, w, h in texels, gutter included
  double texels_per_metre = 0;           // the common scale of all charts
  double fill_ratio = 0;                 // UV area of all triangles / atlas area
  int lscm_charts = 0;                   // charts unfolded by LSCM (the rest planar)

  int vertex_count() const { return static_cast<int>(uvs.size()); }
};

/// Builds the atlas; throws tt::InputError for an empty mesh or bad options.
UvAtlas build_uv_atlas(const geometry::Mesh& mesh, const AtlasOptions& options = {});

/// The mesh with seam vertices duplicated: positions (and normals/colours when present) copied
/// from the source vertex, uvs from the atlas, triangles from the atlas.
geometry::Mesh atlas_mesh(const geometry::Mesh& mesh, const UvAtlas& atlas);

/// Angle/area distortion summary of an atlas against its mesh (for tests and reports).
struct AtlasDistortion {
  double mean_stretch = 0;    // area-weighted mean of sigma_max / sigma_min (1 = conformal)
  double p95_stretch = 0;     // 95th percentile (by area)
  int flipped_triangles = 0;  // triangles with negative orientation in UV
};
AtlasDistortion measure_distortion(const geometry::Mesh& mesh, const UvAtlas& atlas);

}  // namespace tt::texture
