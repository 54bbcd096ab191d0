#pragma once
// The tracking stage (paper Sec. 3.2): recovers the joint angles Θ = {θ_t} of a skinned model
// in every frame by minimising Eq. 3, with
//  - Optimizer::kPowell: the paper's method, Powell's direction-set method over all
//    parameters of all frames at once on the XOR energy (the faithful baseline);
//  - Optimizer::kFast (default): coarse-to-fine Levenberg-Marquardt on a smooth silhouette
//    term (signed distance transform of the input silhouette sampled at the model's contour
//    vertices, and the input contour pulled to the nearest model contour vertex), with analytic
//    Jacobians through LBS and projection and the block structure of Eq. 3 (frame t couples only
//    to t-1, t+1 and frame 0) in a sparse solve; the pose kept is the one of lowest paper energy.
// Every energy reported is the paper's (Eq. 3 with the XOR E_sil of Eq. 4 at full resolution),
// except iterations on coarse pyramid levels, whose E_sil is the XOR of the downsampled masks
// (marked by level_factor > 1).
//
// Cancellation: the stop token is checked at least every frame render (well under 0.2 s);
// when set, track() throws tt::Cancelled (no partial result). Progress: fraction, phase
// "track", message "level 2/3 iteration 4 E=0.0123" (fast) or "iteration 1 line 340/720
// E=..." (Powell). Results do not depend on the number of threads.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/track/track_problem.hpp"
#include "core/util/job.hpp"

namespace tt::track {

enum class Optimizer { kFast, kPowell };
std::string optimizer_name(Optimizer o);
Optimizer parse_optimizer(const std::string& name);  // "fast" / "powell"; InputError otherwise

struct FastOptions {
  /// Downsampling factors, coarse to fine (last must be 1); empty: powers of 2 down to the
  /// smallest factor whose images are still at least min_level_width pixels wide.
  std::vector<int> pyramid;
  int min_level_width = 400;  // 800x600: factors 2 and 1 (the CPU cost is per vertex, not per pixel)
  int iterations = 10;                        // LM iterations per level (at most)
  /// Robust threshold of the silhouette residuals, in pixels of each pyramid level (6 full-
  /// resolution pixels at factor 2): the coarse levels are there for the large motions, and a
  /// threshold shrunk with the image (it was 3 full-resolution pixels at every level) left a limb
  /// 10 degrees off too weak a pull against the priors there (true pose + 10 degrees on arms and
  /// back: E_sil 0.024 instead of 0.0045 at the end).
  double huber_px = 3.0;
  double min_rel_decrease = 2e-4;             // a level ends when an iteration gains less
  /// Appearance term (not in the paper; its Sec. 5 names texture consistency as the missing
  /// cue): 0 turns it off; needs TrackInput::photo and runs at full resolution only. For every
  /// model vertex seen by a camera in two consecutive frames (front-facing, unoccluded, away
  /// from occlusion edges, on texture), the band-passed image value at its projection in frame
  /// t should equal the one in frame t-1: residual (G_t(u_v(θ_t)) - G_{t-1}(u_v(θ_{t-1}))) / g,
  /// g the median image gradient of the samples, i.e. pixels of misregistration along the
  /// texture's gradient; Huber at photo_huber_px; each sample weighs photo_weight input-contour
  /// pixels. It couples consecutive frames like Eq. 5 does, and pins the twists of spine, arms
  /// and head that two silhouettes 90° apart hardly see. Visibility is fixed at the poses
  /// track_fast starts from. With it, the poses kept are the last LM iterate (the surrogate
  /// falls monotonically), not those of lowest XOR energy.
  double photo_weight = 0;
  double photo_huber_px = 1.0;
  double photo_min_cos = 0.4;   // |n · view| of a sample at least
  double photo_edge_px = 3.0;   // samples at least this far from occlusion edges
  double photo_min_gradient = 1.0;  // grey levels per pixel of the band-passed image
};

struct PowellTrackOptions {
  int max_iterations = 20;     // passes over all directions
  double ftol = 1e-4;          // relative decrease per iteration to go on
  double rot_step_deg = 2.0;   // initial direction length of a rotation freedom
  double trans_step_m = 0.01;  // and of a translation freedom
  double line_tol = 0.05;      // Brent tolerance, in direction lengths
  long max_evaluations = -1;   // energy evaluations (each renders the frames that changed)
};

struct TrackOptions {
  Optimizer optimizer = Optimizer::kFast;
  RenderBackend backend = RenderBackend::kCpu;
  EnergyWeights weights;
  FastOptions fast;
  PowellTrackOptions powell;
};

/// One point of the energy curve (paper Fig. 8).
struct EnergyRecord {
  int iteration = 0;        // 0 = the initial poses
  int level_factor = 1;     // image downsampling of the iteration (1 = full resolution)
  EnergyTerms energy;
  double seconds = 0;       // since the start of track()
  long evaluations = 0;     // frame renders (one frame = all its views) so far
};

struct TrackResult {
  std::vector<Eigen::VectorXd> poses;  // θ_t per frame, within the joint limits
  EnergyTerms initial, final;          // paper energies (full resolution)
  std::vector<double> final_sil_per_frame;  // E_sil of each frame at the final poses
  std::vector<EnergyRecord> curve;
  std::string optimizer;
  double seconds = 0;
  long evaluations = 0;
  // Appearance term (FastOptions::photo_weight), 0 when it was off: samples (vertex x view x
  // frame), pairs of consecutive frames compared, and the gradient scale g (grey levels / px).
  long photo_samples = 0, photo_pairs = 0;
  double photo_scale = 0;
};

/// Tracks all frames. initial_poses: one pose (used for every frame, the paper's start) or one
/// per frame (e.g. the previous tracking/refinement iteration). InputError on size mismatch.
TrackResult track(const body::SkinnedModel& model, const TrackInput& input,
                  const std::vector<Eigen::VectorXd>& initial_poses, const TrackOptions& options,
                  const JobContext& ctx = {});

/// The optimisers on a prepared problem (track() builds the problem and calls one of these).
TrackResult track_fast(const TrackProblem& problem, std::vector<Eigen::VectorXd> poses, const FastOptions& options,
                       const JobContext& ctx);
TrackResult track_powell(const TrackProblem& problem, std::vector<Eigen::VectorXd> poses,
                         const PowellTrackOptions& options, const JobContext& ctx);

/// {"optimizer", "seconds", "initial": terms, "final": terms, "curve": [...],
///  "poses": [{dof name: value}...]} (angles in degrees, translations in metres).
nlohmann::json track_result_to_json(const body::Skeleton& s, const TrackResult& r);
nlohmann::json energy_to_json(const EnergyTerms& e);
std::vector<Eigen::VectorXd> poses_from_json(const body::Skeleton& s, const nlohmann::json& j, const std::string& where);

}  // namespace tt::track
