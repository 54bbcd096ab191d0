#pragma once
// Pieces of the reconstruct pipeline that other entry points reuse: evaluation of the models
// against the capture (report.json's heldout_jaccard and ground_truth), the report's plots, and
// texture + export of the final model.
#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/pipeline/project.hpp"
#include "core/util/job.hpp"

namespace tt::pipeline {

/// Held-out Jaccard of the plain SFS hull, the initial hull (both static) and the refined model
/// posed by the tracked angles of each frame; ground-truth distances (frame 0) and joint-angle
/// error when the capture has ground_truth/. Writes distance_to_gt.ply into out_dir when given.
nlohmann::json evaluate_models(const capture::Capture& cap, const geometry::Mesh& sfs, const geometry::Mesh& initial,
                               const body::SkinnedModel& refined, const std::vector<Eigen::VectorXd>& poses,
                               const std::filesystem::path& out_dir);

/// plots/energy.png (paper Fig. 8) and plots/heldout_jaccard.png from a report.
void write_report_plots(const Project& project, const nlohmann::json& report);

struct StageTiming {
  double texture_s = 0, export_s = 0;
};
/// Bakes the texture from all registered views and writes model.glb (and the texture PNG).
StageTiming texture_and_export(const Project& project, const capture::Capture& cap, const body::SkinnedModel& model,
                               const std::vector<Eigen::VectorXd>& poses, int texture_size, const JobContext& ctx);

}  // namespace tt::pipeline
