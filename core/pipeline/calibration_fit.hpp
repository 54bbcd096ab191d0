#pragma once
// The reconstruct cameras' orientation refined against the silhouettes (silhouette coherence
// under circular motion): a camera whose calibrated rotation is off by a fraction of a degree
// places every one of its silhouettes beside the others' hull, which then erodes by that much
// in every view. Each camera's rotation about its own centre is searched (pattern search, a
// few hundredths of a degree) for the one that brings the legs' outlines closest to the hull
// of every view (outline_gap.hpp: the legs stand still while arms and trunk move). The holdout
// cameras are never touched: they judge the model.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/pipeline/project.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/job.hpp"

namespace tt::pipeline {

/// Below this legs' gap (pixels, on the search's coarse hull) the silhouettes agree as well as
/// clean masks of an exactly calibrated rig do, and the search is not run.
inline constexpr double kCoherentGapPx = 1.0;
/// A found rotation is kept only when it narrows the gap by at least this much.
inline constexpr double kMinGainPx = 0.05;
/// Rigs with more reconstruct cameras than this (a dome, a set imported with a camera per view)
/// are not searched: three angles per camera would take hundreds of hulls.
inline constexpr size_t kMaxSearchedCameras = 4;
/// The search's reach about the given rotation, per axis (degrees): a calibration off by more
/// is not noise to refine but a wrong rig.
inline constexpr double kMaxCorrectionDeg = 1.0;

struct CalibrationFit {
  bool searched = false;  // the gap was above kCoherentGapPx (and the rig small enough)
  bool applied = false;   // the found rotations are used (gain >= kMinGainPx)
  std::vector<std::string> cameras;           // the reconstruct cameras, by name
  std::vector<Eigen::Vector3d> rotation_deg;  // per camera: rotation about its x, y, z axes
  double gap_before_px = 0, gap_after_px = 0;  // legs' mean gap on the coarse hull
  int evaluations = 0;
  double seconds = 0;
  nlohmann::json to_json() const;
  static CalibrationFit from_json(const nlohmann::json& j);
};

/// Searches the reconstruct cameras' rotations (see above). `sils`: every reconstruct camera's
/// silhouettes; `hopt`: the plain hull's options (the search meshes coarser). Progress phase
/// "calibration"; honours the stop token.
CalibrationFit fit_calibration(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                               const hull::Options& hopt, const JobContext& ctx);

/// The capture with the fit's rotations applied to its cameras (unchanged where not applied).
capture::Capture with_calibration(const capture::Capture& cap, const CalibrationFit& fit);

/// The project's capture as its last reconstruction saw it: capture.json with the cameras of the
/// project's calibration.json (when there is one), so that views, overlays and textures line up
/// with the model.
capture::Capture project_capture(const Project& p);

}  // namespace tt::pipeline
