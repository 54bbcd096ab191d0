#pragma once
// Iso-surface extraction by marching tetrahedra over a regular grid (each cube split into the
// six Kuhn tetrahedra along its main diagonal, the same split in every cube, so neighbouring
// cubes agree on their shared faces). Vertices on grid edges are shared, so the result is a
// watertight, consistently oriented 2-manifold wherever the field is negative (inside) away
// from the grid border. Sub-voxel accuracy by linear interpolation along edges.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/mesh.hpp"

namespace tt::geometry {

/// Grid point (i, j, k) sits at origin + voxel * (i, j, k).
struct GridSpec {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  float voxel = 1.f;
  int nx = 0, ny = 0, nz = 0;  // number of grid points along each axis
  Eigen::Vector3f point(int i, int j, int k) const { return origin + voxel * Eigen::Vector3f(i, j, k); }
  std::int64_t index(int i, int j, int k) const {
    return static_cast<std::int64_t>(i) + static_cast<std::int64_t>(nx) * (j + static_cast<std::int64_t>(ny) * k);
  }
};

/// A dense scalar field on a grid; negative is inside.
struct ScalarGrid {
  GridSpec spec;
  std::vector<float> values;  // spec.index order
  float at(int i, int j, int k) const { return values[static_cast<size_t>(spec.index(i, j, k))]; }
};

/// Polygonises the listed cells (cell (i,j,k) spans grid points i..i+1 etc., given by the
/// index of its lowest corner) of a field given point-wise by `value` (called only for corners
/// of listed cells; values exactly at iso count as outside). Listing every cell that has a sign
/// change is enough; cells with no sign change produce nothing.
Mesh extract_iso_surface(const GridSpec& spec, const std::vector<std::int64_t>& cells,
                         const std::function<float(int, int, int)>& value, float iso = 0.f);

/// Dense version over every cell of the grid.
Mesh extract_iso_surface(const ScalarGrid& grid, float iso = 0.f);

}  // namespace tt::geometry
