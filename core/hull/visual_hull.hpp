#pragma once
// Shape from silhouette (paper Sec. 3 and 3.3): adaptive evaluation of the hull field of one or
// more pieces and meshing of its zero level set into one closed, oriented 2-manifold.
//
//   geometry::Mesh m = hull::extract(pieces, options, ctx, &stats);
//
// Coarse cells first: a cell whose bound (the pixel radius of its bounding sphere at its depth,
// r_px ~ f r / z, with a safety margin for bilinear sampling and distortion) proves it wholly
// inside or outside is not refined, so the cost grows with the surface area, not the volume.
// Only cells near the surface reach the voxel size; their corners are evaluated exactly and
// meshed with geometry::extract_iso_surface (marching tetrahedra, sub-voxel interpolation). A
// closure pass adds any face neighbour the surface leaves through, so the mesh is watertight
// even if a bound were too optimistic.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/geometry/iso_surface.hpp"
#include "core/geometry/mesh.hpp"
#include "core/hull/hull_field.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/job.hpp"

namespace tt::hull {

struct Options {
  double voxel_m = 0.005;        // finest cell size
  geometry::Box3 box;            // output-frame region to mesh (invalid = the pieces' boxes)
  bool keep_largest = true;      // keep the largest component (the others are counted in Stats)
  int top_level = 0;             // coarsest cell = 2^top_level voxels (0 = automatic)
  double margin = 1.5;           // safety factor on projected cell radii
  double auto_box_margin_m = 0.02;  // added around a working volume found automatically
};

struct Stats {
  geometry::Box3 box;                // meshed region (output frame)
  int nx = 0, ny = 0, nz = 0;        // grid points
  int top_level = 0;
  long long cells_classified = 0;    // bound tests over all levels
  long long cells_inside = 0;        // voxels proven inside (volume / voxel^3)
  long long surface_cells = 0;       // voxel cells near the surface (meshed)
  long long closure_cells = 0;       // cells the closure pass had to add (0 when bounds hold)
  long long points_evaluated = 0;    // exact field evaluations at cell corners
  int components = 0;                // before keeping the largest
  int dropped_components = 0;
  long long dropped_triangles = 0;
  double seconds_box = 0, seconds_classify = 0, seconds_points = 0, seconds_mesh = 0, seconds = 0;
  nlohmann::json to_json() const;
};

/// Meshes the union of the pieces' hulls in the output frame (paper Fig. 4: overlapping pieces
/// merged into one manifold, no mesh booleans). A piece whose box is invalid gets the working
/// volume of its views (working_volume). Progress phase "hull"; honours the stop token.
/// Throws InputError when there is nothing to mesh (empty hull) or the input is unusable.
geometry::Mesh extract(const std::vector<Piece>& pieces, const Options& opt, const JobContext& ctx,
                       Stats* stats = nullptr);

/// The region where the piece's silhouette cones intersect (points not provably outside any
/// view), in the piece's frame, grown by margin_m: found by carving coarse grids over a cube
/// around the cameras' common view point. Works for a turntable and for a fixed dome with one
/// frame; the subject need not stand at the origin. InputError when the cones do not meet or
/// the views cannot bound a volume (all optical axes parallel).
geometry::Box3 working_volume(const Piece& piece, const JobContext& ctx, double margin_m = 0.02);

/// The plain hull of a capture: one piece, identity transforms, every loaded (camera, frame)
/// silhouette with camera_from_piece = world_to_camera * table_to_world_t.
Piece capture_piece(const capture::Capture& cap, const silhouette::SilhouetteSet& sils);

/// The grid of voxel spacing over a region (origin at region.lo, at least 2 points per axis);
/// InputError when an axis would need more than 100000 points.
geometry::GridSpec grid_over(const geometry::Box3& region, double voxel);
/// Grid-point ids of a cell's 8 corners (corner c at +x if c & 1, +y if c & 2, +z if c & 4).
void corner_ids(const geometry::GridSpec& spec, std::int64_t cell, std::int64_t out[8]);
/// Adaptive classification of a grid's cells (exposed for tests and benchmarks): cells of
/// 2^top_level voxels are bounded and split until voxel size. Leaves are voxel cells whose sign
/// could not be proven (lowest-corner index in spec order, sorted).
struct CellClassification {
  std::vector<std::int64_t> surface_cells;
  std::vector<std::array<int, 4>> inside_blocks;  // (i, j, k, level) proven inside
  long long classified = 0;
};
CellClassification classify_cells(const HullField& field, const geometry::GridSpec& spec, int top_level,
                                  double margin, const JobContext& ctx);

}  // namespace tt::hull
