#pragma once
// Evaluation as in the paper: held-out camera Jaccard (Table 2) and ground-truth distances (Fig. 5).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/body/skeleton.hpp"
#include "core/geometry/closest_point.hpp"
#include "core/geometry/mesh.hpp"

namespace tt::pipeline {

/// |A ∩ B| / |A ∪ B| of two 8-bit masks (non-zero = inside); 1 when both are empty.
double jaccard(const cv::Mat& a, const cv::Mat& b);

/// Ground-truth distances between the frame-0 ground truth and a model (both in the table frame).
struct GroundTruthDistance {
  geometry::DistanceStats gt_to_model, model_to_gt;  // metres
  std::vector<float> per_gt_vertex;                  // metres, for the coloured PLY
};
GroundTruthDistance ground_truth_distance(const geometry::Mesh& gt, const geometry::Mesh& model);

nlohmann::json distance_json_mm(const GroundTruthDistance& d);

/// Colours gt vertices by distance: black 0 cm to white 10 cm (paper Fig. 5).
geometry::Mesh colour_by_distance(const geometry::Mesh& gt, const std::vector<float>& distance_m, float white_at_m = 0.10f);

/// Mean absolute joint-angle error (degrees) over rotational freedoms that both skeletons share
/// by name, over all frames; nullopt when no freedom matches.
std::optional<double> joint_angle_error_deg(const body::Skeleton& a, const std::vector<Eigen::VectorXd>& pa,
                                            const body::Skeleton& b, const std::vector<Eigen::VectorXd>& pb);

/// Joint localisation error between two skeletons matched by bone name: the far end (tip) of
/// every bone both have, in the table frame, per frame. `mean_mm` is the mean distance (it
/// includes a skeleton fitted with bones of other lengths); `motion_mm` first removes each bone's
/// mean offset over the frames, so that it measures how well the motion is followed.
struct JointPositionError {
  double mean_mm = 0, motion_mm = 0;
  std::vector<std::pair<std::string, double>> motion_per_bone_mm;  // bone order of `a`
  std::vector<double> motion_per_frame_mm;
};
std::optional<JointPositionError> joint_position_error(const body::Skeleton& a, const std::vector<Eigen::VectorXd>& pa,
                                                        const body::Skeleton& b, const std::vector<Eigen::VectorXd>& pb);

}  // namespace tt::pipeline

namespace tt::capture { struct Capture; }
namespace tt::body { struct SkinnedModel; }

namespace tt::pipeline {

/// Held-out Jaccard per frame (mean over the holdout cameras): the model's silhouette in frame t
/// against the holdout masks. mesh_at(t) gives the model's vertices in the table frame at frame t
/// (a static mesh returns the same vertices for every t). Empty when there is no holdout camera.
std::vector<double> heldout_jaccard_per_frame(const capture::Capture& cap, const std::vector<cv::Mat>& holdout_masks,
                                              const geometry::Mesh& topology,
                                              const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at);

}  // namespace tt::pipeline
