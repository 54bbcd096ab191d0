#pragma once
// Point-to-surface distances: an AABB tree over a mesh's triangles with closest-point queries,
// and one-sided mesh-to-mesh distance statistics (for ground-truth evaluation, paper Fig. 5).
#include <memory>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace tt::geometry {

class TriangleTree {
 public:
  explicit TriangleTree(const Mesh& mesh);
  /// Distance from p to the closest point of the surface; also that point and triangle.
  float distance(const Vec3f& p, Vec3f* closest = nullptr, int* triangle = nullptr) const;

 private:
  struct Node {
    Box3 box;
    int left = -1, right = -1;  // children, or -1
    int first = 0, count = 0;   // triangle range in order_ for leaves
  };
  int build(int first, int count, int depth);
  const Mesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Vec3f> centroid_;
};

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

/// Distances from every point to the surface of `to`.
std::vector<float> point_distances(const std::vector<Vec3f>& points, const Mesh& to);

}  // namespace tt::geometry
