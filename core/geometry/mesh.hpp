#pragma once
// A triangle mesh: positions, triangles, and optional per-vertex normals, colours and UVs.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tt::geometry {

using Vec3f = Eigen::Vector3f;
using Vec2f = Eigen::Vector2f;
using Tri = std::array<int, 3>;

struct Mesh {
  std::vector<Vec3f> vertices;
  std::vector<Tri> triangles;          // counter-clockwise seen from outside
  std::vector<Vec3f> normals;          // empty or one per vertex
  std::vector<std::array<std::uint8_t, 3>> colors;  // empty or one per vertex (RGB)
  std::vector<Vec2f> uvs;              // empty or one per vertex

  bool empty() const { return vertices.empty(); }
};

/// Axis-aligned box.
struct Box3 {
  Vec3f lo{1e30f, 1e30f, 1e30f};
  Vec3f hi{-1e30f, -1e30f, -1e30f};
  bool valid() const { return (hi.array() >= lo.array()).all(); }
  void extend(const Vec3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Vec3f size() const { return hi - lo; }
  Vec3f center() const { return 0.5f * (lo + hi); }
};

Box3 bounding_box(const std::vector<Vec3f>& points);

/// Area-weighted vertex normals (unit length; zero for isolated vertices).
std::vector<Vec3f> vertex_normals(const Mesh& mesh);
/// The same for positions and triangles held apart (e.g. a posed copy of a mesh's vertices).
std::vector<Vec3f> vertex_normals(const std::vector<Vec3f>& vertices, const std::vector<Tri>& triangles);

/// Topology summary of a triangle mesh.
struct MeshTopology {
  int components = 0;        // connected components over shared vertices
  bool closed = false;       // every edge has exactly two incident triangles
  bool manifold = false;     // closed-or-boundary edges, consistently oriented, manifold vertices
  bool oriented = false;     // every interior edge used once in each direction
  int boundary_edges = 0;
  int nonmanifold_edges = 0;
  int nonmanifold_vertices = 0;
  int degenerate_triangles = 0;
  long long euler = 0;       // V - E + F
};
MeshTopology analyse_topology(const Mesh& mesh);

/// Signed volume (positive when outward oriented and closed).
double signed_volume(const Mesh& mesh);

/// Per-vertex component id and the number of components.
int connected_components(const Mesh& mesh, std::vector<int>& component_of_vertex);

/// Keeps only the listed components (by id) and drops unreferenced vertices.
Mesh keep_components(const Mesh& mesh, const std::vector<int>& component_of_vertex,
                     const std::vector<int>& keep);

/// Keeps the component with the most triangles.
Mesh largest_component(const Mesh& mesh);

/// Applies a 4x4 rigid or affine transform to positions (and rotates normals).
Mesh transformed(const Mesh& mesh, const Eigen::Matrix4f& m);

}  // namespace tt::geometry
