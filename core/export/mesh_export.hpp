#pragma once
// The mesh alone (no skeleton) as OBJ or PLY through assimp's exporters, chosen by the file
// extension. With uvs and a texture, OBJ gets a material (<stem>.mtl) whose diffuse map is the
// texture written next to it as <stem>.png. Files are written into a temporary folder and
// renamed into place, so an interrupted export leaves nothing half-written.
#include <filesystem>

#include <opencv2/core.hpp>

#include "core/geometry/mesh.hpp"

namespace tt::export_ {

namespace fs = std::filesystem;

struct MeshExportOptions {
  bool y_up = true;  // convert the table frame (z up) to y up as for glTF; false keeps it
};

/// Formats by extension: ".obj", ".ply" (binary). Throws tt::InputError for other extensions.
/// mesh.uvs (glTF convention, v down) are written flipped to OBJ/assimp's v up.
void export_mesh(const geometry::Mesh& mesh, const fs::path& path, const cv::Mat& texture_bgr = cv::Mat(),
                 const MeshExportOptions& options = {});

}  // namespace tt::export_
