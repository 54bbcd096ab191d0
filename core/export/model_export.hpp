#pragma once
// The whole export stage in one call (what `turntable export` and the reconstruct pipeline
// run): UV atlas of the model's rest mesh, texture baked from every registered view of the
// capture (when one is given), then the file chosen by extension: .glb (skinned, animated,
// textured glTF), .obj (mesh at frame 0 + .mtl + .png) or .ply (mesh at frame 0, with uvs).
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/export/gltf_export.hpp"
#include "core/texture/texture_bake.hpp"
#include "core/texture/uv_atlas.hpp"
#include "core/util/job.hpp"

namespace tt::export_ {

struct ModelExportOptions {
  int texture_size = 1024;
  bool animation = true;          // glTF only
  double fps = 10.0;              // glTF only
  int mesh_frame = 0;             // OBJ/PLY: the frame whose pose shapes the mesh
  texture::AtlasOptions atlas;    // texture_size is taken from above
  texture::BakeOptions bake;
};

struct ModelExportReport {
  int charts = 0;
  int views = 0;                  // views the texture was baked from (0: no capture, grey)
  double seen_fraction = 0;       // of the surface texels
  double atlas_seconds = 0, bake_seconds = 0, write_seconds = 0;
  GltfStats gltf;                 // for .glb
  texture::UvAtlas atlas;         // the atlas and texture that were written (for the studio)
  cv::Mat texture;                // BGR; empty without a capture
};

/// Throws tt::InputError for an unknown extension or inconsistent inputs; `cap` may be null.
ModelExportReport export_model(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                               const capture::Capture* cap, const fs::path& out, const ModelExportOptions& options = {},
                               const JobContext* job = nullptr);

}  // namespace tt::export_
