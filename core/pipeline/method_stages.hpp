#pragma once
// The stages of the method, which reconstruct() (reconstruct.hpp) runs in order. Each stage
// reads what earlier stages left in the run's state and the settings that setting_defs() lists
// for its kind, writes its outputs into the project folder and the state, and is reused (its
// outputs loaded) when its key matches the one in steps.json (stage_log.hpp).
//
//   silhouettes   the capture's masks (segmented when it has none)       always run
//   sfs           plain SFS of every frame (the evaluation's baseline)   sfs_hull.ply
//   initial_hull  hull of grown silhouettes over a window of frames      initial_hull.{ply,json}
//   fit           skeleton placed on the initial hull (or the operator's) skeleton.json
//   skin          bone heat in the fitted pose, rest vertices (Eq. 2)    iter_00/
//   track_k       tracking of iteration k (Eq. 3-6)                      iter_0k/poses.json, energy.json
//   refine_k      per-bone hulls (Eq. 7), skinned again                  iter_0k/mesh.ply, rest.ply, ...
//   final         silhouette fits and tracking passes of the final model final/
//   texture       texture bake and glTF export                           model.glb
//   evaluate      held-out Jaccard and ground truth                      report.json (always run)
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture/capture.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/stage_log.hpp"
#include "core/pipeline/stage_plan.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/track/tracker.hpp"

namespace tt::pipeline {

// Constants of the stages that are not settings: measured choices of the method with no case
// for a user to change them (docs/method.md says why, docs/history.md what was measured). They
// are not in the stages' keys, so changing one is a change of the code, like any other.
/// The iterations' silhouette fit: 4 rounds, at most 12 mm a vertex (short: the next tracking
/// and carving follow it).
constexpr int kIterationFitRounds = 4;
constexpr double kIterationFitMaxTotalM = 0.012;
/// The iterations' fit reads the outline raw: its models are only tracked against, and end
/// better so; the final fits correct the reading.
constexpr bool kIterationFitOutlineCorrection = false;
/// The final fits smooth more than the iterations' (16 against 2 per edge), chosen together
/// with the weight fit they add (docs/history.md, "Skinning weights and joints").
constexpr double kFinalFitSmooth = 16.0;
/// A final cycle's tracking pass before the last: 3 LM iterations or 2 Powell passes (the poses
/// are close already, the next fit moves the model again).
constexpr int kCyclePassLm = 3, kCyclePassPowell = 2;
/// The last pass with the appearance term: 6 LM iterations (each costs about twice as much, and
/// more gain less than 0.0003 held-out); without it the last pass runs to convergence.
constexpr int kLastPassPhotoLm = 6;
/// A frame whose E_sil is over kOutlierSilFactor times the median is restarted (at most
/// kMaxOutlierFrames of them), with 4 LM iterations or Powell passes: the other frames are
/// converged already.
constexpr double kOutlierSilFactor = 2.0;
constexpr int kMaxOutlierFrames = 3, kRestartIterations = 4;

/// What the stages of one reconstruction share.
struct RunState {
  RunState(const Project& p, const ReconstructOptions& o, const JobContext& c, const SnapshotFn& s);

  const Project& project;
  const ReconstructOptions& options;
  const ProjectSettings& S;
  const JobContext& ctx;
  const SnapshotFn& on_snapshot;
  capture::Capture cap;
  std::vector<int> recon;  // reconstruct cameras
  int T = 0;               // frames
  StageLog log;
  std::map<std::string, std::string> keys;  // each finished stage's key
  nlohmann::json report = nlohmann::json::object(), timing = nlohmann::json::object();
  std::vector<nlohmann::json> iteration_timing;  // per iteration: track and refine figures

  silhouette::SilhouetteSet sils;
  hull::Options hopt;
  geometry::Mesh sfs, initial;
  bool moved = false;  // the rigid hull of every frame did not explain the silhouettes
  double noise_px = 0;  // the masks' noise the refinements tolerate (mask_noise_px)
  PlacedSkeleton placed;
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> poses;
  Eigen::VectorXd skinned_at;  // the pose the model was skinned at (frame 0 of its hull)
  track::TrackInput tin;
  track::TrackOptions topt;
  std::optional<track::EnergyTerms> initial_energy;  // the placed poses' (first tracking)
  nlohmann::json initial_energy_cached, per_iteration = nlohmann::json::array();
  nlohmann::json final_energy, fit_cycles = nlohmann::json::array(), restarts = nlohmann::json::array(), appearance;
  std::vector<double> sil_per_frame;  // E_sil of each frame, final model at its final poses

  /// The silhouettes grown by grow_px (initial hull, first tracking), made on first use.
  const silhouette::SilhouetteSet& grown();
  void snapshot(const std::string& phase, int iteration) const;
  /// The spec of a keyed stage of this run (stage_plan.hpp): its key's parts and its outputs.
  StageSpec spec(const std::string& name) const;
  /// Runs a keyed stage: when its key (spec(name)) is recorded and its outputs exist, load();
  /// else compute() and record the key.
  void stage(const std::string& name, const std::function<void()>& load, const std::function<void()>& compute);
  /// Whether every tracking ends with one pose for all frames (a still subject, still_pose on).
  bool holds_still() const { return S.still_pose && !moved; }

 private:
  std::optional<silhouette::SilhouetteSet> grown_;
};

void stage_silhouettes(RunState& r);
void stage_sfs(RunState& r);
void stage_initial_hull(RunState& r);
void stage_fit(RunState& r);
void stage_skin(RunState& r);
void stage_track(RunState& r, int k);
void stage_refine(RunState& r, int k);
void stage_final(RunState& r);
void stage_texture(RunState& r);
void stage_evaluate(RunState& r);

/// Report entries shared by the stages: an energy's terms, a silhouette fit's figures.
nlohmann::json terms_json(const track::EnergyTerms& e);
nlohmann::json fit_json(const refine::SilhouetteFitResult& r, double seconds);

/// A still subject holds one pose: where r.holds_still(), every frame of tr takes each freedom's
/// median over its frames, and tr's final energies are those of that pose. Each frame's own
/// tracking of a subject that did not move scatters by a degree or two, and the refinement would
/// register every view by its frame's error.
void hold_still(const RunState& r, const body::SkinnedModel& model, track::TrackResult& tr);

/// The skinned model of a posed hull: simplified, bone heat in the pose theta, rest vertices by
/// the inverse of Eq. 2; *warnings gets bone heat's report when given.
body::SkinnedModel skin_posed_hull(const RunState& r, const geometry::Mesh& posed_hull, const Eigen::VectorXd& theta,
                                   nlohmann::json* warnings);

}  // namespace tt::pipeline
