#pragma once
// A bounding-volume hierarchy over a mesh's triangles for visibility tests (bone heat: "is the
// bone visible from this vertex", Baran & Popović 2007) and nearest-surface queries.
#include <vector>

#include "core/geometry/mesh.hpp"

namespace tt::body {

class MeshBvh {
 public:
  explicit MeshBvh(const geometry::Mesh& mesh);

  /// True when the open segment from a to b crosses a triangle of the mesh. Triangles that use
  /// vertex ignore_vertex (-1: none) are skipped, and so are hits within a fraction end_eps of
  /// the segment's end b (so a segment may end on the surface).
  bool segment_hits(const geometry::Vec3f& a, const geometry::Vec3f& b, int ignore_vertex = -1,
                    float end_eps = 1e-4f) const;

  /// Number of crossings of the ray from o along +direction d (parity tells inside/outside
  /// for a closed mesh).
  int ray_crossings(const geometry::Vec3f& o, const geometry::Vec3f& d) const;

  /// Smallest t > 0 with o + t d on the mesh, or +inf.
  float ray_first_hit(const geometry::Vec3f& o, const geometry::Vec3f& d) const;

 private:
  struct Node {
    geometry::Box3 box;
    int left = -1, right = -1;  // children, -1 for a leaf
    int begin = 0, end = 0;     // leaf: range in tri_
  };
  int build(int begin, int end);
  template <class F>
  bool visit(const geometry::Vec3f& o, const geometry::Vec3f& inv_d, float tmax, F&& leaf) const;

  const geometry::Mesh& mesh_;
  std::vector<int> tri_;
  std::vector<geometry::Vec3f> centroid_;
  std::vector<Node> nodes_;
};

/// Möller–Trumbore: ray parameter t of the hit of o + t d with triangle (a, b, c), or -1.
float ray_triangle(const geometry::Vec3f& o, const geometry::Vec3f& d, const geometry::Vec3f& a,
                   const geometry::Vec3f& b, const geometry::Vec3f& c);

}  // namespace tt::body
