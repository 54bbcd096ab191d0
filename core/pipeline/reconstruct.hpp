#pragma once
// The whole method (paper Sec. 3): initialise (hull of grown silhouettes -> skeleton fit ->
// bone-heat weights -> rest pose), then iterate tracking (Sec. 3.2) and refinement (Sec. 3.3),
// then texture and export; evaluation (held-out Jaccard, ground truth) into report.json.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/project.hpp"
#include "core/util/job.hpp"

namespace tt::pipeline {

struct ReconstructOptions {
  ProjectSettings settings;
  std::optional<std::filesystem::path> skeleton_file;  // a placed skeleton (as the studio saves it)
  bool texture = true;   // bake a texture and write model.glb
  bool reuse = true;     // reuse finished stages whose key is unchanged
  /// Stop after this stage (stage_names()); empty: run every stage. With `force` holding the
  /// same name, that stage alone is run again (its inputs reused or, when stale, rerun first).
  std::string until;
  std::set<std::string> force;  // stages recomputed even when their key is unchanged
};

/// Snapshots published while the pipeline runs (for the studio: the pose updates as it tracks).
struct PipelineSnapshot {
  std::string phase;
  int iteration = 0;
  std::shared_ptr<const body::SkinnedModel> model;
  std::shared_ptr<const std::vector<Eigen::VectorXd>> poses;
};
using SnapshotFn = std::function<void(const PipelineSnapshot&)>;

/// Runs the pipeline for the project's capture, writing every artefact into the project
/// folder; returns report.json's content (with options.until before the last stage: {"stage",
/// "ran", "reused", "warnings"}, and report.json is left as it was). report.json's `warnings`
/// (lines naming camera and frames: input sanity, the quality gate) and `quality` ("good" or
/// "poor", quality_gate.hpp). tt::InputError for invalid settings or
/// an unknown stage name. Cancellation throws tt::Cancelled (finished steps stay
/// saved and are reused next time).
nlohmann::json reconstruct(const Project& project, const ReconstructOptions& options, const JobContext& ctx,
                           const SnapshotFn& on_snapshot = {});

/// `turntable eval`: evaluates a mesh (static, table frame at frame 0) or a project's final
/// model against a capture (held-out Jaccard, ground-truth distances).
nlohmann::json evaluate_path(const std::filesystem::path& dir_or_mesh, const std::filesystem::path& capture,
                             const JobContext& ctx);

/// The stages of a reconstruction with these settings, in order: silhouettes, sfs,
/// initial_hull, fit, skin, track_1, refine_1, ... track_N, refine_N, final, texture, evaluate
/// (method_stages.hpp says what each does).
std::vector<std::string> stage_names(const ProjectSettings& s);
/// The kind of a stage ("track_2" -> "track"): what setting_defs() lists as reading a setting.
std::string stage_kind(const std::string& stage);
/// The stages a stage's result feeds, directly or not, in order (what becomes stale when it changes).
std::vector<std::string> downstream_stages(const ProjectSettings& s, const std::string& stage);

}  // namespace tt::pipeline
