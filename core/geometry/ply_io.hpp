#pragma once
// PLY reading (ASCII and binary little-endian; triangles or polygons, triangulated as fans)
// and atomic binary writing, with optional per-vertex normals and RGB colours.
#include <filesystem>

#include "core/geometry/mesh.hpp"

namespace tt::geometry {

/// Throws tt::InputError naming the file on anything it cannot read.
Mesh read_ply(const std::filesystem::path& path);

/// Writes binary little-endian PLY atomically; colours and normals when present.
void write_ply(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace tt::geometry
