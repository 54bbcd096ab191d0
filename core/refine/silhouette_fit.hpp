#pragma once
// Silhouette fit of the rest shape: after the last refinement (a union of carved hulls, so a few
// millimetres off wherever the tracked motion was), every rest vertex moves along its normal so
// that the model, posed by the tracked angles of every frame, matches all the reconstruct
// silhouettes at once. The outline vertices of each rendered view (normal across the viewing
// ray, on the rendered outline) measure their image distance to the observed outline (the
// silhouette's signed distance field, sub-pixel), turned into metres by their depth; each
// vertex takes the mean over the views where it is on the outline, a smoothness term spreads it
// over the surface (and to the vertices no view saw on an outline), and a round is kept only
// when the summed XOR of Eq. 4 falls. Topology and UVs are unchanged; the skinning weights too
// unless SilhouetteFitOptions::fit_weights.
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/job.hpp"

namespace tt::refine {

struct SilhouetteFitOptions {
  int rounds = 4;                 // measure-and-move rounds
  double max_step_m = 0.004;      // largest move of one vertex in one round
  double max_total_m = 0.012;     // largest total move of one vertex from its start
  double clamp_px = 6.0;          // image distances beyond this count as this (occlusions, gaps)
  double max_normal_dot = 0.35;   // |n . ray| below this for an outline vertex
  double smooth = 2.0;            // weight of the smoothness term (per edge) against one view
  int smooth_iterations = 30;     // Jacobi iterations of the smoothing solve
  /// An outline vertex (|n . ray| up to max_normal_dot, within a pixel of the rendered outline)
  /// projects up to a pixel inside the model's own outline, so the observed silhouette's signed
  /// distance read there overstates how far the outline falls short: on its own it settles the
  /// model about a third of a pixel larger than the silhouettes. On, the wanted offset is the
  /// observed signed distance less the rendered model's own signed distance at the same point.
  bool outline_correction = true;
  /// Skinning weights fitted too: each outline reading also says how the vertex would move if
  /// its weights shifted between its bones (n . (H_b r - p) per influence b, large where the
  /// bones have turned against each other), so every vertex solves its move along the normal
  /// and its weight changes together (least squares over its readings, the same smoothness for
  /// both, weight_reg per unit of weight squared against changing them), then clamps its
  /// weights to >= 0 and normalises them. Off: the rest shape only.
  bool fit_weights = false;
  double weight_reg = 2e-5;       // m^2 per unit of weight change squared
  double max_weight_step = 0.2;   // largest change of one weight in one round
  double weight_smooth = 2e-3;    // smoothness of the weight changes per edge, m^2 per unit squared
  /// The joints too: before each round's vertex step, every bone's offset from its parent (where
  /// it turns; not the root's, which places the whole skeleton) moves by one least-squares step
  /// over all readings (a vertex of bone b below joint j moves by (L(M_p(θ)) - L(H_b) L(M_p(0))) δ_j,
  /// p = j's parent), kept when the XOR falls. A skeleton fitted to a hull turns its limbs about
  /// pivots a little off the subject's, which no rest shape or weights can make up for in every
  /// frame.
  bool fit_joints = false;
  /// Prior against moving a joint from where this fit started (m^2 of readings per m^2): a joint
  /// the readings hardly see (a leg's when the legs hardly turn) stays put. (Each of the
  /// pipeline's final cycles starts from the previous one's joints; held to the skeleton fit's
  /// joints across all cycles instead, plaid ended at 0.9764 with its joints 30.6 mm from the
  /// true ones, against 0.9769 and 30.0 mm.) Plaid, root excluded:
  /// 10 / 30 / 100 -> held-out 0.9770 / 0.9769 / 0.9762, the joints' mean distance to the true
  /// ones 30.8 / 30.0 / 31.9 mm from the fitted skeleton's 33.0 (with a prior on each step
  /// instead, 0.9773 but 41 mm: unseen joints wandered a step per round).
  double joint_reg = 30.0;
  double max_joint_step_m = 0.01; // largest move of one joint in one round
};

struct SilhouetteFitResult {
  body::SkinnedModel model;
  std::vector<long long> xor_per_round;  // summed XOR pixels before round 1, then after each kept step (joints' too)
  int rounds_kept = 0;
  double mean_move_m = 0;                // mean |total move| over the vertices
  double mean_weight_change = 0;         // fit_weights: mean over vertices of sum_i |w_i - w_i start| / 2
  double max_joint_move_m = 0;           // fit_joints: the largest move of a joint from its start
};

/// Fits model.rest to the silhouettes of `sils` (its cameras and frames) posed by poses (one per
/// capture frame). Checks the stop token between rounds.
SilhouetteFitResult fit_to_silhouettes(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                                       const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                                       const SilhouetteFitOptions& opt, const JobContext& ctx);

}  // namespace tt::refine
