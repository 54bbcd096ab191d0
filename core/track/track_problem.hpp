#pragma once
// The tracking energy of the paper's Eq. 3,
//   E(Θ) = E_sil + α_kin E_kin + α_smooth E_smooth,
// over the poses Θ = {θ_0 .. θ_{T-1}} of a skinned model (frame index 0 is the paper's t = 1).
//
// Units (the paper gives none; chosen so that α_kin = 0.4 and α_smooth = 0.25 balance):
//  - E_sil (Eq. 4): per image the XOR pixel count divided by width*height, summed over the
//    images (cameras x frames): dimensionless. A 1-pixel band around a typical 800x600 body
//    silhouette is about 0.003 per image.
//  - E_smooth (Eq. 5): Σ_t |θ_t - θ_{t-1}|^2 with rotations in RADIANS and translations in
//    METRES. A 1° step of one freedom costs 0.25 * 3.0e-4 = 7.6e-5: about the XOR of a
//    40-pixel sliver, so the term breaks ties among poses with equal silhouettes without
//    holding back real wobble (a 1° error of an arm costs ~1e-3 in E_sil). In degrees the
//    same step would cost 0.25, more than every silhouette error in a capture together.
//  - E_kin (Eq. 6): Σ_{t>0} Σ_points |X(θ_t) - X(θ_0)|^2 in METRES (kin_unit_m = 1; set
//    kin_unit_m = 0.01 for centimetres, which turns the term into a near-hard constraint). The
//    points are the ankle (origin) and toe (tip) of every foot bone: bones whose name contains
//    "foot" (else the two lowest leaf bones of the rest pose).
// Joint limits: every pose is clamped to the skeleton's limits before it is evaluated
// (projection), so the energy of a pose outside the limits is that of its projection.
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"

namespace tt::track {

/// What tracking sees of a capture.
struct TrackInput {
  std::vector<capture::Camera> cameras;     // all cameras of the capture
  std::vector<capture::Frame> frames;       // frame t: table_to_world
  std::vector<int> camera_indices;          // cameras used (the reconstruct cameras)
  std::vector<std::vector<cv::Mat>> masks;  // masks[t][k] of camera camera_indices[k], CV_8UC1, >= 128 is the subject
  /// Optional: photo[t][k] = photometric_image() of the colour image (the fast optimiser's
  /// appearance term, FastOptions::photo_weight); empty when not used.
  std::vector<std::vector<cv::Mat>> photo;

  int frame_count() const { return static_cast<int>(frames.size()); }
  int view_count() const { return static_cast<int>(camera_indices.size()); }
  const capture::Camera& camera(int k) const { return cameras.at(camera_indices.at(k)); }
  /// camera_from_table of view k at frame t.
  Eigen::Matrix4d camera_from_table(int k, int t) const;
  /// InputError naming the frame/camera for missing or mis-sized masks, bad indices.
  void validate() const;
};

/// The image the appearance term compares: grey levels (0-255) band-passed (difference of
/// Gaussians, sigma 1.2 and 8 px), which keeps the texture and drops the smooth shading, then
/// divided by the local RMS of the band (sigma 6 px, plus 3 grey levels so that flat regions
/// stay flat) and scaled by 30: the shading that changes as the table turns the surface under
/// the lights multiplies the texture by a smooth factor, which this cancels to first order.
/// CV_32FC1 of the image's size.
cv::Mat photometric_image(const cv::Mat& bgr);

/// The reconstruct cameras of a capture with their masks (loaded from masks/; InputError when absent).
TrackInput make_track_input(const capture::Capture& cap);

struct EnergyWeights {
  double alpha_kin = 0.4;      // Eq. 3
  double alpha_smooth = 0.25;  // Eq. 3
  double kin_unit_m = 1.0;     // length unit of E_kin in metres (see above)
};

struct EnergyTerms {
  double sil = 0, kin = 0, smooth = 0, total = 0;  // total = sil + α_kin kin + α_smooth smooth
};

/// The energy over a fixed model and input; evaluation renders only the frames asked for.
/// Calls for different frames may run concurrently; calls for the same frame may not.
class TrackProblem {
 public:
  TrackProblem(const body::SkinnedModel& model, const TrackInput& input, const EnergyWeights& weights,
               RenderBackend backend = RenderBackend::kCpu);

  int frame_count() const { return input_.frame_count(); }
  int view_count() const { return input_.view_count(); }
  int dof_count() const { return model_.skeleton.dof_count(); }
  const body::SkinnedModel& model() const { return model_; }
  const TrackInput& input() const { return input_; }
  const EnergyWeights& weights() const { return weights_; }
  const SilhouetteRenderer& renderer() const { return *renderer_; }
  const InputMask& input_mask(int t, int k) const { return inputs_[t][k]; }

  /// Clamped to the joint limits.
  Eigen::VectorXd clamp(const Eigen::VectorXd& theta) const { return model_.skeleton.clamp(theta); }
  /// Posed vertices (Eq. 2) of the clamped pose.
  std::vector<geometry::Vec3f> posed_vertices(const Eigen::VectorXd& theta) const;

  /// Eq. 4 restricted to frame t: Σ_k XOR_k / (w_k h_k). Renders the frame's views.
  double sil_energy(int t, const Eigen::VectorXd& theta) const;
  /// The model silhouette of view k at frame t (for reports and tests).
  cv::Mat model_mask(int t, int k, const Eigen::VectorXd& theta) const;

  /// The foot points (ankle and toe per foot) in the table frame, metres.
  std::vector<Eigen::Vector3d> foot_points(const Eigen::VectorXd& theta) const;
  const std::vector<int>& foot_bones() const { return foot_bones_; }
  /// Eq. 6 term of one frame t > 0 given its foot points and frame 0's, in kin_unit_m^2.
  double kin_term(const std::vector<Eigen::Vector3d>& feet_t, const std::vector<Eigen::Vector3d>& feet_0) const;
  /// Eq. 5 term between consecutive poses (radians / metres, squared).
  double smooth_term(const Eigen::VectorXd& theta_t, const Eigen::VectorXd& theta_prev) const;
  /// Per freedom: the factor that turns its value into E_smooth units (π/180 or 1).
  const Eigen::VectorXd& smooth_scale() const { return smooth_scale_; }

  /// Frames rendered by sil_energy so far (each renders all views of one frame).
  long frame_renders() const { return frame_renders_.load(); }

  /// All terms for all frames (frames rendered in parallel).
  /// sil_per_frame (optional) receives the E_sil term of each frame.
  EnergyTerms energy(const std::vector<Eigen::VectorXd>& poses, std::vector<double>* sil_per_frame = nullptr) const;
  /// Combines per-frame silhouette terms with the priors of the (clamped) poses.
  EnergyTerms combine(const std::vector<double>& sil_per_frame, const std::vector<Eigen::VectorXd>& poses) const;

 private:
  body::SkinnedModel model_;
  TrackInput input_;
  EnergyWeights weights_;
  std::unique_ptr<SilhouetteRenderer> renderer_;
  std::vector<std::vector<InputMask>> inputs_;
  mutable std::vector<std::vector<MaskBuffer>> buffers_;  // per image, reused
  std::vector<Eigen::Matrix4d> rest_inverse_;             // M̂_b^{-1}
  std::vector<int> foot_bones_;
  Eigen::VectorXd smooth_scale_;
  mutable std::atomic<long> frame_renders_{0};
};

/// Bones whose name contains "foot" (case-insensitive); else the two lowest leaves at rest.
std::vector<int> find_foot_bones(const body::Skeleton& s);

}  // namespace tt::track
