#pragma once
// The one bounding-volume hierarchy over a mesh's triangles: closest-point queries (ground-truth
// distances, paper Fig. 5) and ray queries (bone heat's inside and visibility tests) with a
// watertight ray-triangle test; and one-sided mesh-to-mesh distance statistics.
#include <memory>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace tt::geometry {

class TriangleTree {
 public:
  explicit TriangleTree(const Mesh& mesh);
  /// Distance from p to the closest point of the surface; also that point and triangle.
  float distance(const Vec3f& p, Vec3f* closest = nullptr, int* triangle = nullptr) const;

  /// True when the open segment from a to b crosses a triangle of the mesh. Triangles that use
  /// vertex ignore_vertex (-1: none) are skipped, and so are hits within a fraction end_eps of
  /// the segment's end b (so a segment may end on the surface).
  bool segment_hits(const Vec3f& a, const Vec3f& b, int ignore_vertex = -1, float end_eps = 1e-4f) const;
  /// Number of crossings of the ray from o along +d: every crossing of a closed mesh counted
  /// once, so its parity tells inside from outside. A ray that passes exactly through an edge or
  /// a vertex is cast again along a slightly turned direction.
  int ray_crossings(const Vec3f& o, const Vec3f& d) const;
  /// How many times the mesh's closed, outward-facing parts enclose p (the crossings of a ray
  /// from p, +1 leaving, -1 entering): > 0 inside, also where closed parts overlap, whose
  /// parity would say outside.
  int winding_number(const Vec3f& p) const;
  /// Smallest t > 0 with o + t d on the mesh, or +inf.
  float ray_first_hit(const Vec3f& o, const Vec3f& d) const;

 private:
  struct Node {
    Box3 box;
    int left = -1, right = -1;  // children, or -1
    int first = 0, count = 0;   // triangle range in order_ for leaves
  };
  int build(int first, int count, int depth);
  int ray_count(const Vec3f& o, const Vec3f& d, bool winding) const;
  /// Calls leaf(triangle) for the triangles of every node the ray o + t d, 0 <= t <= tmax, meets;
  /// stops early when leaf returns true.
  template <class F>
  bool visit_ray(const Vec3f& o, const Vec3f& d, float tmax, F&& leaf) const;
  const Mesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Vec3f> centroid_;
};

/// Watertight ray-triangle intersection (Woop, Benthin and Wald 2013): the ray o + t d meets the
/// triangle (a, b, c) at t (returned), or -1; rays through a shared edge meet exactly one of the
/// two triangles unless they pass exactly through it, which sets *on_edge (when given).
float ray_triangle(const Vec3f& o, const Vec3f& d, const Vec3f& a, const Vec3f& b, const Vec3f& c,
                   bool* on_edge = nullptr);

/// Closest point on triangle (a, b, c) to p.
Vec3f closest_point_on_triangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c);

struct DistanceStats {
  double mean = 0, p90 = 0, max = 0;
};
/// Distances from every vertex of `from` to the surface of `to` (per-vertex list optional).
DistanceStats surface_distance(const Mesh& from, const Mesh& to, std::vector<float>* per_vertex = nullptr);

/// Statistics of a list of distances (mean, 90th percentile, max; zeros when empty).
DistanceStats distance_stats(const std::vector<float>& d);

/// `count` points spread uniformly over the surface (each triangle drawn with probability
/// proportional to its area, uniform inside it), deterministic in `seed`. Area-weighted
/// statistics over them do not favour the finely meshed parts of a body (hands, face).
std::vector<Vec3f> sample_surface(const Mesh& mesh, int count, unsigned long long seed = 1);

/// For every point on (or near) the surface of `mesh`: whether it is seen from outside, i.e. a
/// ray from it along one of `directions` directions spread over the sphere leaves the mesh
/// without meeting it. Surface no camera can see (inside a mouth, an ear canal) is not.
std::vector<char> seen_from_outside(const Mesh& mesh, const std::vector<Vec3f>& points, int directions = 64);

/// Distances from every point to the surface of `to`.
std::vector<float> point_distances(const std::vector<Vec3f>& points, const Mesh& to);

}  // namespace tt::geometry
