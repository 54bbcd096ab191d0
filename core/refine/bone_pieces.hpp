#pragma once
// Refinement (paper Sec. 3.3): the tracked motion registers every silhouette in the frame of
// each bone (P^b_i,t = P_i,t M_b(θ_t), Eq. 7); each bone's piece of SFS geometry G_b is bounded
// by the box of the previous model's rest vertices with weight >= τ to that bone,
//   bounds^b = AABB({ M̂_b^{-1} v̂_k : w_kb >= τ }),
// and is brought to the table frame at frame 0 by M_b(θ_0). The union G = ∪_b G_b is meshed once.
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/hull/hull_field.hpp"
#include "core/silhouette/capture_silhouettes.hpp"

namespace tt::refine {

struct RefineOptions {
  double tau = 0.05;           // weight threshold of the bone boxes (paper: 0.05)
  double box_margin_m = 0.01;  // boxes grown by this much (the previous geometry is approximate)
  int min_vertices = 20;       // bones with fewer vertices above τ get no piece of their own
  /// Each box also covers the bone itself, from its joint to its tip (leaf bones: the tip pushed
  /// out by leaf_extension, for the hand beyond the wrist), grown by segment_radius_m, so a limb
  /// the previous model lost (carved away by motion) can grow back once it is tracked.
  double segment_radius_m = 0.06;
  double leaf_extension = 1.8;
  /// Views each bone's hull may disagree with (hull::Piece::outlier_views): a point stays when
  /// at most this many of the bone's views see it outside their silhouette.
  int outlier_views = 0;
};

/// One hull piece per bone that has enough vertices of weight >= τ (bone frame, its views over
/// all frames and reconstruct cameras of `sils`, table0_from_piece = M_b(θ_0)).
std::vector<hull::Piece> bone_pieces(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                                     const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                                     const RefineOptions& opt = {});

}  // namespace tt::refine
