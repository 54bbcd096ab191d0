#pragma once
// Texture baking from all registered views (the paper's "single average texture", made
// robust): the model is posed by the tracked θ_t of each frame (Eq. 2) and seen by each
// reconstruct camera; every texel of the atlas is a point on the surface whose colour is
// sampled in the views that see it (visibility by a depth test against the posed model), each
// sample weighted by the viewing angle and by the distance from occlusion/silhouette edges
// (where misregistration hurts most). Per texel the best samples are kept and blended as a
// weighted mean after rejecting outliers from the weighted median; unseen texels, the gutters
// and the empty atlas are filled from their neighbours by push-pull.
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/texture/uv_atlas.hpp"
#include "core/util/job.hpp"

namespace tt::texture {

struct BakeOptions {
  double depth_tolerance_m = 0.012;  // a texel is visible when within this of the z-buffer
  double edge_jump_m = 0.04;         // depth jump that counts as an occlusion edge
  double edge_margin_px = 1.5;       // samples closer than this to an edge are dropped
  double edge_ramp_px = 6.0;         // weight ramps from 0 to 1 over this distance past the margin
  double min_cos = 0.15;             // grazing views (cos of the viewing angle below) are dropped
  int max_samples = 6;               // best-weighted samples kept per texel
  double outlier_threshold = 0.1;    // colour distance (0..1, max channel) from the weighted median
  bool use_masks = true;             // reject samples outside the subject mask when masks exist
  int frame_step = 1;                // use every n-th frame
  float border_px = 1.5f;            // chart border ring baked from the surface (bilinear support)
};

/// One registered view: a camera looking at the model posed by poses[pose].
struct BakeView {
  const capture::Camera* camera = nullptr;
  Eigen::Matrix4d camera_from_table = Eigen::Matrix4d::Identity();
  int pose = 0;      // index into the poses given to the baker
  cv::Mat image;     // CV_8UC3 BGR, camera size
  cv::Mat mask;      // optional CV_8UC1 (>= 128 subject)
};

struct BakeResult {
  cv::Mat texture_bgr;      // CV_8UC3, atlas size, every texel filled
  cv::Mat weight;           // CV_32FC1 summed sample weight per texel (0: filled from neighbours)
  int views_used = 0;
  double seen_fraction = 0; // fraction of surface texels seen by at least one view
  double rejected_fraction = 0;  // fraction of kept samples rejected as outliers
};

/// Bakes from every (frame step, reconstruct camera) of a capture; poses[t] is the pose of
/// cap.frames[t]. Images (and masks when present) are loaded one view at a time.
BakeResult bake_texture(const body::SkinnedModel& model, const UvAtlas& atlas, const std::vector<Eigen::VectorXd>& poses,
                        const capture::Capture& cap, const BakeOptions& options = {}, const JobContext* job = nullptr);

/// Bakes from views given by a callback (view i of n, produced on demand).
BakeResult bake_texture(const body::SkinnedModel& model, const UvAtlas& atlas, const std::vector<Eigen::VectorXd>& poses,
                        int view_count, const std::function<BakeView(int)>& view, const BakeOptions& options = {},
                        const JobContext* job = nullptr);

/// Fills every texel with zero weight from its neighbours (push-pull over an image pyramid).
/// colour: CV_32FC3 (weighted colours are not expected: plain colours where weight > 0).
void push_pull_fill(cv::Mat& colour, const cv::Mat& weight);

}  // namespace tt::texture
