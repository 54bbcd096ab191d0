#pragma once
// The whole method (paper Sec. 3): initialise (hull of grown silhouettes -> skeleton fit ->
// bone-heat weights -> rest pose), then iterate tracking (Sec. 3.2) and refinement (Sec. 3.3),
// then texture and export; evaluation (held-out Jaccard, ground truth) into report.json.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/pipeline/project.hpp"
#include "core/util/job.hpp"

namespace tt::pipeline {

struct ReconstructOptions {
  ProjectSettings settings;
  std::optional<std::filesystem::path> skeleton_file;  // a placed skeleton (as the studio saves it)
  bool texture = true;   // bake a texture and write model.glb
  bool reuse = true;     // reuse finished steps whose inputs are unchanged
  std::string backend = "cpu";  // silhouette renderer for tracking: cpu | gl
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
/// folder; returns report.json's content. Cancellation throws tt::Cancelled (finished steps stay
/// saved and are reused next time).
nlohmann::json reconstruct(const Project& project, const ReconstructOptions& options, const JobContext& ctx,
                           const SnapshotFn& on_snapshot = {});

/// `turntable eval`: evaluates a mesh (static, table frame at frame 0) or a project's final
/// model against a capture (held-out Jaccard, ground-truth distances).
nlohmann::json evaluate_path(const std::filesystem::path& dir_or_mesh, const std::filesystem::path& capture,
                             const JobContext& ctx);

/// Steps that a studio job can run alone (each loads its inputs from the project folder).
enum class Step { kSegment, kInitialHull, kFit, kSkin, kTrack, kRefine, kLoop, kTexture, kExport };
const char* step_name(Step s);

}  // namespace tt::pipeline
