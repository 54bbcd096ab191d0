#pragma once
// The project folder: every artefact of a reconstruction, so any step can be rerun or inspected.
//
//   <project>/project.json        {"format": "turntable-project", "version": 1, "capture": path, "settings": {...}}
//   <project>/skeleton.json       the fitted or operator-edited skeleton + its pose θ_pose at frame 0
//                                 {"skeleton": ..., "pose": {...}, "source": "auto"|"edited"}
//   <project>/initial_hull.ply    hull of grown silhouettes (table frame, frame 0)
//   <project>/sfs_hull.ply        plain SFS (no growing, no motion compensation), for evaluation
//   <project>/iter_00/            the initial skinned model: rest.ply, weights.json, skeleton.json
//   <project>/iter_NN/            after iteration NN: poses.json (tracked θ_t), mesh.ply (refined,
//                                 table frame at frame 0), rest.ply, weights.json, skeleton.json, energy.json
//   <project>/model.ply           the final mesh in the table frame at frame 0
//   <project>/model.glb           textured, skinned, animated glTF
//   <project>/final/              the final skinned model (rest.ply, weights.json, skeleton.json, poses.json)
//   <project>/report.json, plots/*.png, distance_to_gt.ply
// Every file is written atomically; a step whose outputs exist with a matching input stamp is reused.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/texture/uv_atlas.hpp"

namespace tt::pipeline {

namespace fs = std::filesystem;

struct ProjectSettings {
  int iterations = 4;
  std::string optimizer = "fast";  // fast | powell
  double voxel_mm = 5.0;
  int grow_px = 6;
  int texture_size = 1024;
  /// The initial hull uses the frames from frame 0 on while the table has turned at most this
  /// much (degrees): few enough that the subject's small motion does not carve its limbs away,
  /// many enough that the views surround it. 360 or more: every frame (the paper's choice)...
  double init_span_deg = 90;
  /// ... unless a wider window (360, then 180 degrees) gives a rigid hull that covers at least
  /// this share of its frames' silhouette pixels (the subject kept still enough there).
  double init_coverage = 0.985;
  /// Where the subject moved (the initial hull needed a narrower window of frames), refinement
  /// carves with silhouettes grown by this much at the first iteration, shrinking linearly to
  /// none at the last.
  double refine_grow_px = 3;
  /// The first tracking (the initial model: the hull of silhouettes grown by grow_px) runs
  /// against the silhouettes grown by as much only. Tracked against the exact silhouettes, the
  /// fat model pulls the poses away from the truth where it sticks out (with the true skeleton
  /// and pose placed, 7.9 degrees off on average after the first tracking on wobble, 2.5 with
  /// a grown pass), and later iterations do not recover. false = the exact silhouettes only
  /// (the paper's).
  bool first_track_grown = true;
  /// Refinement: a point stays in a bone's hull when at most this many of the bone's views
  /// (frames x cameras) see it outside their silhouette, so a frame whose tracked pose is a
  /// little off does not carve the bone (refine::RefineOptions::outlier_views).
  int outlier_views = 2;
  /// Silhouette fit (refine::fit_to_silhouettes): after each refinement the rest shape is
  /// fitted to every silhouette at the tracked poses, and after the last one this many cycles of
  /// (fit, full-resolution tracking pass) fit shape and poses alternately. 0 = neither (the
  /// paper's method as it is).
  int fit_cycles = 5;
  /// The final fits (fit_cycles) fit the skinning weights too (refine::SilhouetteFitOptions::
  /// fit_weights): bone heat blends a joint by distance along the surface, not the way the
  /// subject's shoulders, hips and neck fold, and where the bones turned against each other the
  /// silhouettes say how it does. false = the rest shape only.
  bool fit_weights = true;
  /// The final fits move the skeleton's joints too (refine::SilhouetteFitOptions::fit_joints):
  /// the skeleton fitted to the initial hull turns the limbs about pivots a little off the
  /// subject's. false = the fitted skeleton as it is.
  bool fit_joints = true;
  /// Appearance term of the final step's tracking passes (track::FastOptions::photo_weight,
  /// fast optimiser only; not in the paper, whose Sec. 5 names texture consistency as the
  /// missing cue): every model vertex seen in two consecutive frames of a camera should show
  /// the same band-passed image value there. Pins the twists of spine, arms and head that two
  /// silhouettes 90° apart hardly see. 0 = off (silhouettes only).
  double photo_weight = 2.0;
  /// Skinned carving of the last refinement (refine::skinned_carve): a point of the union of
  /// bone hulls is removed when, posed by Eq. 2 with the weights of the nearest model vertex at
  /// the tracked poses, it falls more than this many pixels outside a silhouette (the union
  /// keeps volume no single rigid bone's views could carve where bones blend, e.g. in front of
  /// a shoulder). 0 = off (the paper's union as it is).
  double skinned_carve_px = 1.0;
  int model_triangles = 40000;  // hull meshes are simplified (QEM) to this many triangles before skinning; 0 = keep
};

struct Project {
  fs::path root;
  fs::path capture;  // absolute path of the capture folder
  ProjectSettings settings;

  fs::path path(const std::string& rel) const { return root / rel; }
  fs::path iteration_dir(int k) const;
};

/// Creates (or reopens) a project folder for a capture.
Project create_project(const fs::path& root, const fs::path& capture, const ProjectSettings& settings);
/// Opens an existing project; tt::InputError when project.json is missing or malformed.
Project open_project(const fs::path& root);
/// Default project folder for a capture: "<capture>.project" next to it.
fs::path default_project_dir(const fs::path& capture);
bool is_project_dir(const fs::path& dir);

/// The skeleton placed on the subject: skeleton (with its fitted scales) and pose at frame 0.
struct PlacedSkeleton {
  body::Skeleton skeleton;
  Eigen::VectorXd pose;
  std::string source = "auto";  // auto | edited
};
void save_placed_skeleton(const fs::path& file, const PlacedSkeleton& s);
PlacedSkeleton load_placed_skeleton(const fs::path& file);

/// A skinned model saved as rest.ply + weights.json + skeleton.json in a folder.
void save_skinned_model(const fs::path& dir, const body::SkinnedModel& m);
body::SkinnedModel load_skinned_model(const fs::path& dir);

/// The export's UV atlas and texture next to a saved skinned model: atlas.json + texture.png.
void save_texture_atlas(const fs::path& dir, const texture::UvAtlas& atlas, const cv::Mat& texture_bgr);
/// `base` split at the atlas seams (texture::atlas_mesh; weights follow their source vertex) with
/// its texture; nullopt when dir has no atlas or the atlas does not belong to `base`.
struct TexturedModel {
  body::SkinnedModel model;
  cv::Mat texture;
};
std::optional<TexturedModel> load_textured_model(const fs::path& dir, const body::SkinnedModel& base);

/// Per-frame poses (poses.json: {"frames": [{dof: value}, ...]}).
void save_poses(const fs::path& file, const body::Skeleton& s, const std::vector<Eigen::VectorXd>& poses);
std::vector<Eigen::VectorXd> load_poses(const fs::path& file, const body::Skeleton& s);

/// The final model and its tracked poses (what export and the studio show).
struct FinalModel {
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> poses;
};
std::optional<FinalModel> load_final_model(const Project& p);

}  // namespace tt::pipeline
