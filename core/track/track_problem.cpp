#include "core/track/track_problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::track {

Eigen::Matrix4d TrackInput::camera_from_table(int k, int t) const {
  return camera(k).world_to_camera * frames.at(t).table_to_world;
}

void TrackInput::validate() const {
  if (frames.empty()) input_error("track input: no frames");
  if (camera_indices.empty()) input_error("track input: no cameras to track with");
  for (int c : camera_indices)
    if (c < 0 || c >= static_cast<int>(cameras.size()))
      input_error("track input: camera index " + std::to_string(c) + " out of range");
  if (masks.size() != frames.size())
    input_error("track input: " + std::to_string(masks.size()) + " mask frames for " + std::to_string(frames.size()) +
                " frames");
  for (int t = 0; t < frame_count(); ++t) {
    if (static_cast<int>(masks[t].size()) != view_count())
      input_error("track input: frame " + std::to_string(t) + ": expected " + std::to_string(view_count()) + " masks");
    if (!photo.empty() && (photo.size() != masks.size() || static_cast<int>(photo[t].size()) != view_count()))
      input_error("track input: frame " + std::to_string(t) + ": expected " + std::to_string(view_count()) + " photometric images");
    for (int k = 0; k < view_count(); ++k) {
      if (!photo.empty() && (photo[t][k].type() != CV_32FC1 || photo[t][k].size() != masks[t][k].size()))
        input_error("track input: frame " + std::to_string(t) + " camera " + camera(k).name + ": photometric image must be float of the mask's size");
      const cv::Mat& m = masks[t][k];
      const auto& cam = camera(k);
      if (m.empty() || m.type() != CV_8UC1 || m.cols != cam.width || m.rows != cam.height)
        input_error("track input: frame " + std::to_string(t) + " camera " + cam.name + ": mask must be 8-bit " +
                    std::to_string(cam.width) + "x" + std::to_string(cam.height));
    }
  }
}

cv::Mat photometric_image(const cv::Mat& bgr) {
  cv::Mat grey, f, fine, coarse;
  if (bgr.channels() == 3) cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  else grey = bgr;
  grey.convertTo(f, CV_32F);
  cv::GaussianBlur(f, fine, cv::Size(0, 0), 1.2);
  cv::GaussianBlur(f, coarse, cv::Size(0, 0), 8.0);
  const cv::Mat band = fine - coarse;
  // Local contrast normalisation: the shading is a smooth factor on the texture, so dividing
  // by the local RMS of the band-passed image cancels it to first order; eps keeps flat
  // regions (noise) from being amplified.
  cv::Mat sq, rms;
  cv::multiply(band, band, sq);
  cv::GaussianBlur(sq, rms, cv::Size(0, 0), 6.0);
  const double eps = 3.0;  // grey levels
  rms += eps * eps;
  cv::sqrt(rms, rms);
  cv::Mat out;
  cv::divide(band, rms, out, 30.0);
  return out;
}

TrackInput make_track_input(const capture::Capture& cap) {
  TrackInput in;
  in.cameras = cap.cameras;
  in.frames = cap.frames;
  in.camera_indices = cap.reconstruct_cameras();
  for (int c : in.camera_indices)
    if (!cap.has_masks(c)) input_error(cap.root.string() + ": camera " + cap.cameras[c].name + " has no masks/ to track with");
  in.masks.resize(cap.frames.size());
  for (size_t t = 0; t < cap.frames.size(); ++t)
    for (int c : in.camera_indices) in.masks[t].push_back(cap.load_mask(c, static_cast<int>(t)));
  in.validate();
  return in;
}

std::vector<int> find_foot_bones(const body::Skeleton& s) {
  std::vector<int> feet;
  for (int b = 0; b < s.bone_count(); ++b) {
    std::string n = s.bones[b].name;
    std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
    if (n.find("foot") != std::string::npos) feet.push_back(b);
  }
  if (!feet.empty()) return feet;
  const auto M = body::forward_kinematics(s, s.zero_pose());
  std::vector<std::pair<double, int>> leaves;
  for (int b = 1; b < s.bone_count(); ++b)
    if (s.children(b).empty()) leaves.push_back({M[b](2, 3), b});
  std::sort(leaves.begin(), leaves.end());
  for (size_t i = 0; i < leaves.size() && i < 2; ++i) feet.push_back(leaves[i].second);
  std::sort(feet.begin(), feet.end());
  return feet;
}

TrackProblem::TrackProblem(const body::SkinnedModel& model, const TrackInput& input, const EnergyWeights& weights,
                           RenderBackend backend)
    : model_(model), input_(input), weights_(weights) {
  model_.skeleton.validate("track: skeleton");
  if (model_.weights.size() != model_.rest.vertices.size())
    input_error("track: skin weights for " + std::to_string(model_.weights.size()) + " vertices, mesh has " +
                std::to_string(model_.rest.vertices.size()));
  if (model_.rest.triangles.empty()) input_error("track: the model mesh has no triangles");
  input_.validate();
  renderer_ = make_silhouette_renderer(backend, model_.rest);
  inputs_.resize(frame_count());
  buffers_.resize(frame_count());
  for (int t = 0; t < frame_count(); ++t) {
    buffers_[t].resize(view_count());
    for (int k = 0; k < view_count(); ++k) inputs_[t].push_back(prepare_input_mask(input_.masks[t][k]));
  }
  for (const auto& M : body::forward_kinematics(model_.skeleton, model_.skeleton.zero_pose()))
    rest_inverse_.push_back(M.inverse());
  foot_bones_ = find_foot_bones(model_.skeleton);
  smooth_scale_ = Eigen::VectorXd::Ones(dof_count());
  int i = 0;
  for (const auto& b : model_.skeleton.bones)
    for (const auto& d : b.dofs) smooth_scale_[i++] = d.type == body::DofType::kRotation ? M_PI / 180.0 : 1.0;
}

std::vector<geometry::Vec3f> TrackProblem::posed_vertices(const Eigen::VectorXd& theta) const {
  const auto M = body::forward_kinematics(model_.skeleton, clamp(theta));
  std::vector<Eigen::Matrix4d> H(M.size());
  for (size_t b = 0; b < M.size(); ++b) H[b] = M[b] * rest_inverse_[b];  // H_b = M_b M̂_b^{-1}
  return body::skin_vertices(model_.rest.vertices, model_.weights, H);  // Eq. 2
}

double TrackProblem::sil_energy(int t, const Eigen::VectorXd& theta) const {
  const auto posed = posed_vertices(theta);
  ++frame_renders_;
  std::vector<double> e(view_count(), 0.0);
  tt::parallel_for(0, view_count(), [&](size_t k) {
    const auto& cam = input_.camera(static_cast<int>(k));
    MaskBuffer& buf = buffers_[t][k];
    renderer_->render(posed, cam, input_.camera_from_table(static_cast<int>(k), t), buf);
    e[k] = static_cast<double>(xor_count(buf, inputs_[t][k])) / (static_cast<double>(cam.width) * cam.height);  // Eq. 4
  });
  double s = 0;
  for (double v : e) s += v;
  return s;
}

cv::Mat TrackProblem::model_mask(int t, int k, const Eigen::VectorXd& theta) const {
  MaskBuffer buf;
  renderer_->render(posed_vertices(theta), input_.camera(k), input_.camera_from_table(k, t), buf);
  return buf.mask;
}

std::vector<Eigen::Vector3d> TrackProblem::foot_points(const Eigen::VectorXd& theta) const {
  const auto M = body::forward_kinematics(model_.skeleton, clamp(theta));
  std::vector<Eigen::Vector3d> p;
  for (int b : foot_bones_) {
    p.push_back(M[b].topRightCorner<3, 1>());
    p.push_back(M[b].topLeftCorner<3, 3>() * model_.skeleton.bones[b].tip + M[b].topRightCorner<3, 1>());
  }
  return p;
}

double TrackProblem::kin_term(const std::vector<Eigen::Vector3d>& feet_t, const std::vector<Eigen::Vector3d>& feet_0) const {
  double s = 0;
  for (size_t i = 0; i < feet_t.size(); ++i) s += ((feet_t[i] - feet_0[i]) / weights_.kin_unit_m).squaredNorm();  // Eq. 6
  return s;
}

double TrackProblem::smooth_term(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return (clamp(a) - clamp(b)).cwiseProduct(smooth_scale_).squaredNorm();  // Eq. 5
}

EnergyTerms TrackProblem::combine(const std::vector<double>& sil, const std::vector<Eigen::VectorXd>& poses) const {
  EnergyTerms e;
  for (double s : sil) e.sil += s;
  const auto feet0 = foot_points(poses[0]);
  for (int t = 1; t < frame_count(); ++t) {
    e.kin += kin_term(foot_points(poses[t]), feet0);
    e.smooth += smooth_term(poses[t], poses[t - 1]);
  }
  e.total = e.sil + weights_.alpha_kin * e.kin + weights_.alpha_smooth * e.smooth;  // Eq. 3
  return e;
}

EnergyTerms TrackProblem::energy(const std::vector<Eigen::VectorXd>& poses, std::vector<double>* sil_per_frame) const {
  if (static_cast<int>(poses.size()) != frame_count())
    input_error("track: " + std::to_string(poses.size()) + " poses for " + std::to_string(frame_count()) + " frames");
  std::vector<double> sil(frame_count(), 0.0);
  tt::parallel_for(0, frame_count(), [&](size_t t) { sil[t] = sil_energy(static_cast<int>(t), poses[t]); });
  const EnergyTerms e = combine(sil, poses);
  if (sil_per_frame) *sil_per_frame = std::move(sil);
  return e;
}

}  // namespace tt::track
