#pragma once
// Real skinned bodies from outside the project, for synthetic captures and tests:
//  - MakeHuman: base.obj (group "body" = the skin) + a .mhskel rig (each joint is the mean of
//    listed vertices of base.obj) + default_weights.mhw (weights of the 163-bone default rig; a
//    rig such as cmu_mb maps them through each bone's "weights_reference"/"reference" list, and
//    default-rig bones no bone lists go to their nearest listed ancestor, as MakeHuman does).
//  - skinned glTF (CesiumMan.glb) through tinygltf: mesh, UVs, base-colour texture, skin, joints.
//
// Both come back as a RiggedBody in the table frame (z up, metres, feet on z = 0, facing -y):
// `model` is a SkinnedModel whose skeleton is the body's own joint hierarchy at its rest pose
// (every bone frame axis-aligned with the table frame at its joint, freedoms rz ry rx without
// limits, tip = the bone's tail or its first child's joint). Pose it with
//   body::pose_mesh(body.model, theta)          // θ in the rig's own dof order (dof_names())
// which is exactly Eq. 2 with the body's own weights. To drive it with our default skeleton,
// fit the default skeleton to body.model.rest (fit_skeleton) and re-skin with bone heat.
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"

namespace tt::body {

struct RiggedBody {
  SkinnedModel model;                 // skeleton = the body's rig, rest = mesh at rest, weights
  std::vector<int> source_vertex;     // per mesh vertex: its index in the source file
  /// MakeHuman: per mesh vertex the strongest artist bone before keeping 4 (for comparisons).
  std::vector<int> strongest_bone;
  /// MakeHuman: per rig bone the segments (head, tail) of the reference-rig bones whose weights
  /// it takes (its "weights_reference"/"reference" bones and their unlisted descendants), at the
  /// mesh's joints: the bone's full extent, e.g. all finger phalanges for a one-bone "fingers"
  /// bone. For bone_heat_weights_multi. Empty for glTF.
  std::vector<std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>> reference_segments;
  cv::Mat texture;                    // BGR8 base colour (glTF), empty when none; uvs in model.rest.uvs
  double source_to_metres = 1.0;
  Eigen::Matrix4d source_to_table = Eigen::Matrix4d::Identity();  // source coordinates -> table frame
};

struct MakeHumanFiles {
  std::filesystem::path obj;       // base.obj
  std::filesystem::path skeleton;  // cmu_mb.mhskel (or default.mhskel)
  std::filesystem::path reference_skeleton;  // default.mhskel (hierarchy of the weights' bones)
  std::filesystem::path weights;   // default_weights.mhw
  std::string group = "body";      // OBJ group to keep
  /// The files of a MakeHuman folder (base.obj, cmu_mb.mhskel, default.mhskel, default_weights.mhw).
  static MakeHumanFiles in(const std::filesystem::path& folder, const std::string& rig = "cmu_mb.mhskel");
};

/// Loads the MakeHuman body (quads split into triangles, unused vertices dropped; UVs are not
/// kept because base.obj has seams). MakeHuman units are decimetres, y up, facing +z.
RiggedBody load_makehuman(const MakeHumanFiles& files);

/// Loads the first skinned mesh of a glTF/GLB file (all its primitives, UVs, base-colour texture,
/// skin weights (4 strongest), joint hierarchy at the bind pose). glTF is y up, facing +z, metres;
/// CesiumMan's node transforms (z up) are applied, so the body stands.
RiggedBody load_gltf_body(const std::filesystem::path& path);

/// Simple OBJ reading: the vertices of the faces of `group` (all faces when empty), polygons
/// fanned into triangles. source_index gets the OBJ vertex index of every kept vertex.
geometry::Mesh read_obj_group(const std::filesystem::path& path, const std::string& group,
                              std::vector<int>* source_index = nullptr,
                              std::vector<geometry::Vec3f>* all_vertices = nullptr);

}  // namespace tt::body
