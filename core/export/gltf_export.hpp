#pragma once
// glTF 2.0 binary (.glb) export of the textured, skinned, animated model through tinygltf.
//
// Coordinates: glTF wants metres and y up; the table frame is z up. All data is converted by
// C = gltf_from_table() (a -90° turn about x: (x, y, z) -> (x, z, -y)): vertices v' = C v̂,
// the root joint's local transform is C T_0 R_0(θ), so every joint's global transform is
// C M_b(θ) (Eq. 1) and the inverse bind matrices are (C M̂_b)^-1 with M̂_b = M_b(0).
// Each bone is one node whose TRS reproduces T_b R_b(θ_b) (rigid, decomposed into a translation
// and a unit quaternion); the nodes' TRS are the rest pose (θ = 0) and the animation has one
// keyframe per capture frame (LINEAR, options.fps) with rotations for every bone with freedoms
// and translations for bones with translation freedoms (root motion), so the tracked wobble
// plays back. Mesh: POSITION, NORMAL, TEXCOORD_0 (atlas; seam vertices duplicated), JOINTS_0,
// WEIGHTS_0 (float, renormalised to sum to 1, unused slots joint 0 weight 0); PBR material
// (metallic 0, roughness 1) with the baked base-colour texture embedded as PNG.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/texture/uv_atlas.hpp"

namespace tt::export_ {

namespace fs = std::filesystem;

struct GltfOptions {
  bool animation = true;     // false: rest pose only, no animation
  double fps = 10.0;         // one keyframe per capture frame
  int png_compression = 1;   // zlib level for the embedded texture (0..9; speed over size)
  std::string name = "turntable_model";
};

struct GltfStats {
  size_t bytes = 0;
  int vertices = 0;          // after seam duplication
  int triangles = 0;
  int joints = 0;
  int frames = 0;            // animation keyframes (0 without animation)
  double png_seconds = 0;    // time spent encoding the texture
};

/// (x, y, z)_table -> (x, z, -y)_glTF.
Eigen::Matrix4d gltf_from_table();

/// Builds the .glb in memory. `atlas` may be empty (no uvs: one vertex per mesh vertex, no
/// TEXCOORD_0) and `texture_bgr` may be empty (plain grey material). Throws tt::InputError on
/// inconsistent inputs (naming the bone or frame).
std::string glb_bytes(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                      const texture::UvAtlas& atlas, const cv::Mat& texture_bgr, const GltfOptions& options = {},
                      GltfStats* stats = nullptr);

/// Writes the .glb atomically.
GltfStats export_glb(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                     const texture::UvAtlas& atlas, const cv::Mat& texture_bgr, const fs::path& path,
                     const GltfOptions& options = {});

/// Normalised skinning weights of one vertex as glTF wants them: at most 4 distinct joints,
/// non-negative, sorted by weight, summing to 1 in float; unused slots joint 0 weight 0; a
/// vertex without influences is bound to joint 0.
void gltf_vertex_weights(const body::SkinWeights& w, size_t k, std::array<int, 4>& joints, std::array<float, 4>& weights);

}  // namespace tt::export_
