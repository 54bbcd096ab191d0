#pragma once
// Mesh simplification by quadric-error-metric edge collapse (Garland & Heckbert 1997,
// "Surface simplification using quadric error metrics").
//
// Every vertex carries the sum of the (area-weighted) plane quadrics K_p = p p^T of the
// input triangles around it; an edge (a, b) costs v^T (Q_a + Q_b) v at its optimal position v
// (the minimiser of the quadric, or the best point on the segment when the quadric is
// singular). Edges are collapsed cheapest first from a 4-ary heap of half-edges with lazy
// deletion (a popped entry whose cost has grown is re-queued; costs only grow as quadrics add
// up). Before each collapse the result is checked, and the collapse is skipped (and retried
// once its neighbourhood changes) when it would
//   - break the link condition (Dey et al.: the one-rings of a and b share exactly the two
//     opposite vertices, and (a, b, c, d) is not a tetrahedron) -> closed 2-manifold
//     topology, connected components and genus are kept;
//   - turn a triangle's normal by more than acos(min_normal_dot) (no flips, no fold-overs);
//   - produce a degenerate or sliver triangle (the worst triangle around the edge falls below
//     min_quality and below half the worst quality before the collapse).
// Vertices on boundary or non-manifold edges of the input are never moved or removed, so
// an open or non-manifold input keeps its boundary and its defects as they were.
#include <cstddef>

#include "core/geometry/mesh.hpp"

namespace tt::geometry {

struct SimplifyOptions {
  int target_triangles = 40000;  // stop when the mesh has at most this many triangles
  /// A collapse whose error exceeds this is never made (metres: RMS distance of the new
  /// vertex to the planes of the input triangles it stands for). Simplification stops when
  /// the target is reached or no allowed collapse remains.
  double max_error_m = 1e30;
  double min_normal_dot = 0.2;   // cosine of the largest allowed normal rotation per triangle
  double min_quality = 0.1;      // 4 sqrt(3) area / sum of squared edges, 1 = equilateral
};

struct SimplifyStats {
  int input_triangles = 0, output_triangles = 0;
  int input_vertices = 0, output_vertices = 0;
  long long collapses = 0;
  long long rejected_topology = 0;  // link condition / tetrahedron / locked vertex
  long long rejected_geometry = 0;  // normal flip or sliver
  long long rejected_error = 0;     // above max_error_m
  int passes = 0;                   // heap builds (one, plus one more each time the heap ran dry)
  double max_error_m = 0;           // largest error of a collapse made
};

/// Simplifies `in` towards opts.target_triangles. Returns a compact mesh (only referenced
/// vertices, reindexed). Vertex colours are carried (area-weighted blend of the collapsed
/// vertices); normals are recomputed when the input had them; UVs are dropped.
/// Throws tt::InputError for triangle indices out of range or a negative target.
Mesh simplify(const Mesh& in, const SimplifyOptions& opts, SimplifyStats* stats = nullptr);

}  // namespace tt::geometry
