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

/// The body parts ground-truth distances are broken down by; every surface point of the ground
/// truth belongs to the part of its nearest true bone.
enum class BodyPart { kHands, kForearms, kUpperArms, kHead, kTrunk, kLegs };
constexpr int kBodyPartCount = 6;
const char* body_part_name(BodyPart p);

/// The part of each point: its nearest bone segment (joint to tip) of skeleton `s` posed at θ,
/// by the bone's role (synth::bone_role: hands, forearms = radius, upper arms = humerus, head and
/// neck, legs = femur to toes, the rest trunk).
std::vector<BodyPart> label_body_parts(const std::vector<geometry::Vec3f>& points, const body::Skeleton& s,
                                       const Eigen::VectorXd& theta);

/// Ground-truth distances between the frame-0 ground truth and a model (both in the table frame).
/// The statistics are area-weighted: taken over points spread uniformly over each surface, so
/// that finely meshed parts (a body's hands, face) do not outweigh the rest.
struct GroundTruthDistance {
  /// Metres, area-weighted. gt_to_model and the parts are over the surface seen from outside
  /// (geometry::seen_from_outside: a silhouette, or any camera, never sees the inside of a mouth
  /// or an ear canal); gt_to_model_all_surface over all of it.
  geometry::DistanceStats gt_to_model, model_to_gt, gt_to_model_all_surface;
  double outer_share = 1;  // of the ground-truth surface seen from outside
  geometry::DistanceStats gt_to_model_per_vertex;    // metres, over the ground truth's vertices
  std::vector<float> per_gt_vertex;                  // metres, for the coloured PLY
  struct Part {
    geometry::DistanceStats gt_to_model;  // area-weighted over the part's surface
    double area_share = 0;                // of the whole ground-truth surface
    double completeness = 0;              // share of the part's surface within kCompleteWithinM of the model
  };
  std::vector<Part> parts;  // by BodyPart; empty when no skeleton was given
};
constexpr double kCompleteWithinM = 0.01;
/// The ground truth's side of the measure, made once for every model measured against it: its
/// uniform surface samples, which of them are seen from outside, and the parts of those (empty
/// without a skeleton). Keeps a pointer to gt.
struct GroundTruthSamples {
  const geometry::Mesh* gt = nullptr;
  int samples = 0;
  std::vector<geometry::Vec3f> all;
  std::vector<char> seen;       // of all
  std::vector<BodyPart> part;   // of the samples seen, in order
};
GroundTruthSamples ground_truth_samples(const geometry::Mesh& gt, const body::Skeleton* skeleton = nullptr,
                                        const Eigen::VectorXd* theta = nullptr, int samples = 100000);
GroundTruthDistance ground_truth_distance(const GroundTruthSamples& g, const geometry::Mesh& model);

/// `skeleton` and `theta` (the ground truth's own, at the mesh's frame) label the parts; without
/// them `parts` stays empty.
GroundTruthDistance ground_truth_distance(const geometry::Mesh& gt, const geometry::Mesh& model,
                                          const body::Skeleton* skeleton = nullptr,
                                          const Eigen::VectorXd* theta = nullptr, int samples = 100000);

/// {gt_to_model, model_to_gt, gt_to_model_all_surface, gt_to_model_per_vertex: {mean, p90, max}}
/// in millimetres, and outer_share.
nlohmann::json distance_json_mm(const GroundTruthDistance& d);
/// {hands: {mean, p90, max, area_share, completeness}, ...} in millimetres; null without parts.
nlohmann::json parts_json_mm(const GroundTruthDistance& d);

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

/// The one rendering of a model into the views: its silhouette (CV_8UC1, 0 / 255) in camera
/// cameras[k] at frame frames[i] is handed to fn(k, i, mask), the views in parallel (mesh_at is
/// called once per frame). mesh_at(t) as below.
void render_views(const capture::Capture& cap, const std::vector<int>& cameras, const std::vector<int>& frames,
                  const geometry::Mesh& topology, const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at,
                  const std::function<void(size_t k, size_t i, const cv::Mat& mask)>& fn);

/// Jaccard of the model's silhouette against mask_of(c, t) for every frame t and camera
/// cameras[k]: out[t][k]. mesh_at(t) as below.
std::vector<std::vector<double>> view_jaccard(const capture::Capture& cap, const std::vector<int>& cameras,
                                              const std::function<cv::Mat(int, int)>& mask_of,
                                              const geometry::Mesh& topology,
                                              const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at);

/// Held-out Jaccard per frame (mean over the holdout cameras): the model's silhouette in frame t
/// against the holdout masks. mesh_at(t) gives the model's vertices in the table frame at frame t
/// (a static mesh returns the same vertices for every t). Empty when there is no holdout camera.
std::vector<double> heldout_jaccard_per_frame(const capture::Capture& cap, const std::vector<cv::Mat>& holdout_masks,
                                              const geometry::Mesh& topology,
                                              const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at);

}  // namespace tt::pipeline
