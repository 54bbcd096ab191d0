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
#include "core/track/tracker.hpp"

namespace tt::pipeline {

namespace fs = std::filesystem;

/// The reconstruction's settings. Their names, ranges, help and the stages that read them are
/// declared in settings.hpp (setting_defs()); the defaults are here. Why each exists and what it
/// measured: docs/method.md.
struct ProjectSettings {
  int iterations = 4;                                  // tracking/refinement iterations
  track::Optimizer optimizer = track::Optimizer::kFast;
  track::RenderBackend backend = track::RenderBackend::kCpu;  // silhouette renderer for tracking
  double voxel_mm = 5.0;                               // hull voxel size
  int grow_px = 6;                                     // silhouette growth of the initial hull
  int texture_size = 1024;
  double init_span_deg = 90;      // the initial hull's narrowest window of frames (turn, degrees)
  double init_coverage = 0.985;   // a wider window is taken when its rigid hull covers this much
  double refine_grow_px = 3;      // growth of the first refinement's silhouettes where the subject moved
  bool first_track_grown = true;  // the first tracking against silhouettes grown like the hull's
  bool limb_proxies = true;       // capsules stand in for limbs the model lost (tracking, refinement)
  bool still_pose = true;         // a still subject is tracked to one pose shared by every frame
  bool arm_freedoms = true;       // the fitted skeleton's elbows bend sideways and its clavicles roll
  int outlier_views = 2;          // views of a bone a refined point may fall outside of
  int fit_cycles = 5;             // final (silhouette fit, tracking pass) cycles; 0 = no fits at all
  bool fit_weights = true;        // the final fits fit the skinning weights too
  bool fit_joints = true;         // the final fits move the joints too
  double photo_weight = 2.0;      // appearance term of the final tracking passes; 0 = off
  double skinned_carve_px = 1.0;  // the last refinement's skinned carving tolerance; 0 = off
  bool noise_tolerance = true;    // the refinements' carving tolerates the masks' measured noise
  bool calibration_fit = true;    // the reconstruct cameras' rotations refined against the silhouettes
  int model_triangles = 40000;    // hull meshes are simplified to this many triangles; 0 = keep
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
/// The text save_placed_skeleton writes.
std::string placed_skeleton_text(const PlacedSkeleton& s);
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
