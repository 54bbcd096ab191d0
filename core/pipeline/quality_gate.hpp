#pragma once
// The quality gate (issue 26): how well the final model explains the silhouettes it was made
// from. Every reconstruct view's Jaccard of the model's silhouette against the input one; a
// model below the thresholds is called poor (report.json `quality`), with a warning naming the
// worst cameras and frames. The thresholds and their measurements: docs/reliability.md.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/silhouette/capture_silhouettes.hpp"

namespace tt::pipeline {

/// A camera whose views' mean Jaccard falls below this, or one view below kPoorViewJaccard,
/// makes the model poor.
constexpr double kPoorCameraJaccard = 0.80;
constexpr double kPoorViewJaccard = 0.70;

struct QualityGate {
  bool poor = false;
  nlohmann::json figures;  // report.json's quality_gate: per view, per camera, worst views, thresholds
  std::string warning;     // empty when good
};

/// The gate for the model posed at poses[t] against the set's silhouettes (ungrown).
QualityGate quality_gate(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                         const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses);

}  // namespace tt::pipeline
