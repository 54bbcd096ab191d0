#include "core/pipeline/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <opencv2/core.hpp>

#include "core/body/skeleton.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

double jaccard(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == CV_8UC1 && b.type() == CV_8UC1);
  cv::Mat i, u;
  cv::bitwise_and(a > 0, b > 0, i);
  cv::bitwise_or(a > 0, b > 0, u);
  const int nu = cv::countNonZero(u);
  return nu == 0 ? 1.0 : static_cast<double>(cv::countNonZero(i)) / nu;
}

const char* body_part_name(BodyPart p) {
  static const char* names[kBodyPartCount] = {"hands", "forearms", "upper_arms", "head", "trunk", "legs"};
  return names[static_cast<int>(p)];
}

namespace {

BodyPart part_of_role(synth::BoneRole r) {
  using R = synth::BoneRole;
  switch (r) {
    case R::kHand: return BodyPart::kHands;
    case R::kRadius: return BodyPart::kForearms;
    case R::kHumerus: return BodyPart::kUpperArms;
    case R::kNeck:
    case R::kHead: return BodyPart::kHead;
    case R::kFemur:
    case R::kTibia:
    case R::kFoot:
    case R::kToes: return BodyPart::kLegs;
    default: return BodyPart::kTrunk;
  }
}

float segment_distance(const geometry::Vec3f& p, const geometry::Vec3f& a, const geometry::Vec3f& b) {
  const geometry::Vec3f ab = b - a;
  const float len2 = ab.squaredNorm();
  const float u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.f, 1.f) : 0.f;
  return (a + u * ab - p).norm();
}

}  // namespace

std::vector<BodyPart> label_body_parts(const std::vector<geometry::Vec3f>& points, const body::Skeleton& s,
                                       const Eigen::VectorXd& theta) {
  const auto M = body::forward_kinematics(s, theta);
  const std::vector<synth::RoleOf> roles = synth::bone_roles(s);
  struct Seg {
    geometry::Vec3f a, b;
    BodyPart part;
  };
  std::vector<Seg> segs;
  for (int b = 0; b < s.bone_count(); ++b) {
    const Eigen::Matrix4d& m = M[static_cast<size_t>(b)];
    const Eigen::Vector3d tip = (m * s.bones[static_cast<size_t>(b)].tip.homogeneous()).head<3>();
    segs.push_back({m.topRightCorner<3, 1>().cast<float>(), tip.cast<float>(), part_of_role(roles[static_cast<size_t>(b)].role)});
  }
  std::vector<BodyPart> out(points.size(), BodyPart::kTrunk);
  tt::parallel_for(0, points.size(), [&](size_t i) {
    float best = std::numeric_limits<float>::max();
    for (const Seg& g : segs)
      if (const float d = segment_distance(points[i], g.a, g.b); d < best) {
        best = d;
        out[i] = g.part;
      }
  });
  return out;
}

GroundTruthSamples ground_truth_samples(const geometry::Mesh& gt, const body::Skeleton* skeleton, const Eigen::VectorXd* theta,
                                        int samples) {
  GroundTruthSamples g;
  g.gt = &gt;
  g.samples = samples;
  g.all = geometry::sample_surface(gt, samples, 1);
  g.seen = geometry::seen_from_outside(gt, g.all);
  std::vector<geometry::Vec3f> outer;
  for (size_t i = 0; i < g.all.size(); ++i)
    if (g.seen[i]) outer.push_back(g.all[i]);
  if (skeleton && theta && !outer.empty()) g.part = label_body_parts(outer, *skeleton, *theta);
  return g;
}

GroundTruthDistance ground_truth_distance(const GroundTruthSamples& g, const geometry::Mesh& model) {
  GroundTruthDistance d;
  const geometry::Mesh& gt = *g.gt;
  // The ground truth's vertices and its surface samples against one tree of the model.
  std::vector<geometry::Vec3f> queries = gt.vertices;
  queries.insert(queries.end(), g.all.begin(), g.all.end());
  std::vector<float> to_all = geometry::point_distances(queries, model);
  d.per_gt_vertex.assign(to_all.begin(), to_all.begin() + static_cast<long>(gt.vertices.size()));
  to_all.erase(to_all.begin(), to_all.begin() + static_cast<long>(gt.vertices.size()));
  d.gt_to_model_per_vertex = geometry::distance_stats(d.per_gt_vertex);
  d.gt_to_model_all_surface = geometry::distance_stats(to_all);
  std::vector<float> to_model;  // of the samples seen from outside
  for (size_t i = 0; i < g.all.size(); ++i)
    if (g.seen[i]) to_model.push_back(to_all[i]);
  d.outer_share = g.all.empty() ? 1.0 : static_cast<double>(to_model.size()) / static_cast<double>(g.all.size());
  d.gt_to_model = geometry::distance_stats(to_model);
  d.model_to_gt = geometry::distance_stats(geometry::point_distances(geometry::sample_surface(model, g.samples, 2), gt));
  if (g.part.empty()) return d;
  std::vector<std::vector<float>> by_part(kBodyPartCount);
  for (size_t i = 0; i < to_model.size(); ++i) by_part[static_cast<size_t>(g.part[i])].push_back(to_model[i]);
  for (const auto& v : by_part) {
    GroundTruthDistance::Part p;
    p.gt_to_model = geometry::distance_stats(v);
    p.area_share = static_cast<double>(v.size()) / static_cast<double>(to_model.size());
    const auto near = std::count_if(v.begin(), v.end(), [](float x) { return x <= kCompleteWithinM; });
    p.completeness = v.empty() ? 1.0 : static_cast<double>(near) / static_cast<double>(v.size());
    d.parts.push_back(p);
  }
  return d;
}

GroundTruthDistance ground_truth_distance(const geometry::Mesh& gt, const geometry::Mesh& model, const body::Skeleton* skeleton,
                                          const Eigen::VectorXd* theta, int samples) {
  return ground_truth_distance(ground_truth_samples(gt, skeleton, theta, samples), model);
}

namespace {
nlohmann::json stats_mm(const geometry::DistanceStats& s) {
  return nlohmann::json{{"mean", s.mean * 1000.0}, {"p90", s.p90 * 1000.0}, {"max", s.max * 1000.0}};
}
}  // namespace

nlohmann::json distance_json_mm(const GroundTruthDistance& d) {
  return {{"gt_to_model", stats_mm(d.gt_to_model)}, {"model_to_gt", stats_mm(d.model_to_gt)},
          {"gt_to_model_all_surface", stats_mm(d.gt_to_model_all_surface)},
          {"gt_to_model_per_vertex", stats_mm(d.gt_to_model_per_vertex)}, {"outer_share", d.outer_share}};
}

nlohmann::json parts_json_mm(const GroundTruthDistance& d) {
  if (d.parts.empty()) return nullptr;
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < kBodyPartCount; ++k) {
    const auto& p = d.parts[static_cast<size_t>(k)];
    nlohmann::json e = stats_mm(p.gt_to_model);
    e["area_share"] = p.area_share;
    e["completeness"] = p.completeness;
    j[body_part_name(static_cast<BodyPart>(k))] = e;
  }
  return j;
}

geometry::Mesh colour_by_distance(const geometry::Mesh& gt, const std::vector<float>& dist, float white_at_m) {
  geometry::Mesh m = gt;
  m.colors.resize(m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    const float t = std::clamp(i < dist.size() ? dist[i] / white_at_m : 1.f, 0.f, 1.f);
    const auto g = static_cast<std::uint8_t>(std::lround(255.f * t));
    m.colors[i] = {g, g, g};
  }
  return m;
}

std::optional<double> joint_angle_error_deg(const body::Skeleton& a, const std::vector<Eigen::VectorXd>& pa,
                                            const body::Skeleton& b, const std::vector<Eigen::VectorXd>& pb) {
  std::map<std::string, int> ib;
  {
    int k = 0;
    for (const auto& bone : b.bones)
      for (const auto& d : bone.dofs) {
        if (d.type == body::DofType::kRotation && bone.parent >= 0) ib[bone.name + "." + d.name()] = k;
        ++k;
      }
  }
  std::vector<std::pair<int, int>> pairs;
  int k = 0;
  for (const auto& bone : a.bones)
    for (const auto& d : bone.dofs) {
      auto it = ib.find(bone.name + "." + d.name());
      if (it != ib.end() && d.type == body::DofType::kRotation) pairs.push_back({k, it->second});
      ++k;
    }
  const size_t frames = std::min(pa.size(), pb.size());
  if (pairs.empty() || frames == 0) return std::nullopt;
  double sum = 0;
  for (size_t t = 0; t < frames; ++t)
    for (auto [i, j] : pairs) sum += std::abs(pa[t][i] - pb[t][j]);
  return sum / static_cast<double>(pairs.size() * frames);
}

std::optional<JointPositionError> joint_position_error(const body::Skeleton& a, const std::vector<Eigen::VectorXd>& pa,
                                                        const body::Skeleton& b, const std::vector<Eigen::VectorXd>& pb) {
  std::vector<std::pair<int, int>> pairs;  // (bone of a, bone of b)
  for (int i = 0; i < a.bone_count(); ++i)
    if (const int j = b.bone_index(a.bones[static_cast<size_t>(i)].name); j >= 0) pairs.push_back({i, j});
  const size_t T = std::min(pa.size(), pb.size());
  if (pairs.empty() || T == 0) return std::nullopt;
  const size_t P = pairs.size();
  std::vector<Eigen::Vector3d> d(T * P);  // tip of a - tip of b
  for (size_t t = 0; t < T; ++t) {
    const auto ta = body::tip_positions(a, body::forward_kinematics(a, pa[t]));
    const auto tb = body::tip_positions(b, body::forward_kinematics(b, pb[t]));
    for (size_t k = 0; k < P; ++k)
      d[t * P + k] = ta[static_cast<size_t>(pairs[k].first)] - tb[static_cast<size_t>(pairs[k].second)];
  }
  JointPositionError e;
  e.motion_per_frame_mm.assign(T, 0.0);
  for (size_t k = 0; k < P; ++k) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t t = 0; t < T; ++t) mean += d[t * P + k];
    mean /= static_cast<double>(T);
    double sum = 0;
    for (size_t t = 0; t < T; ++t) {
      const double m = (d[t * P + k] - mean).norm() * 1000.0;
      sum += m;
      e.motion_per_frame_mm[t] += m / static_cast<double>(P);
      e.mean_mm += d[t * P + k].norm() * 1000.0 / static_cast<double>(T * P);
    }
    e.motion_per_bone_mm.push_back({a.bones[static_cast<size_t>(pairs[k].first)].name, sum / static_cast<double>(T)});
    e.motion_mm += sum / static_cast<double>(T * P);
  }
  return e;
}

}  // namespace tt::pipeline

#include "core/capture/capture.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

void render_views(const capture::Capture& cap, const std::vector<int>& cameras, const std::vector<int>& frames,
                  const geometry::Mesh& topology, const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at,
                  const std::function<void(size_t k, size_t i, const cv::Mat& mask)>& fn) {
  if (cameras.empty() || topology.triangles.empty()) return;
  const auto renderer = track::make_silhouette_renderer(track::RenderBackend::kCpu, topology);
  tt::parallel_for(0, frames.size(), [&](size_t i) {
    const int t = frames[i];
    const auto verts = mesh_at(t);
    for (size_t k = 0; k < cameras.size(); ++k) {
      const int c = cameras[k];
      track::MaskBuffer buf;
      renderer->render(verts, cap.cameras[static_cast<size_t>(c)], cap.camera_from_table(c, t), buf);
      fn(k, i, buf.mask);
    }
  });
}

std::vector<std::vector<double>> view_jaccard(const capture::Capture& cap, const std::vector<int>& cameras,
                                              const std::function<cv::Mat(int, int)>& mask_of,
                                              const geometry::Mesh& topology,
                                              const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at) {
  const int T = static_cast<int>(cap.frames.size());
  std::vector<std::vector<double>> out(static_cast<size_t>(T), std::vector<double>(cameras.size(), 0.0));
  std::vector<int> frames(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) frames[static_cast<size_t>(t)] = t;
  render_views(cap, cameras, frames, topology, mesh_at, [&](size_t k, size_t t, const cv::Mat& mask) {
    out[t][k] = jaccard(mask, mask_of(cameras[k], static_cast<int>(t)));
  });
  return out;
}

std::vector<double> heldout_jaccard_per_frame(const capture::Capture& cap, const std::vector<cv::Mat>& holdout_masks,
                                              const geometry::Mesh& topology,
                                              const std::function<std::vector<geometry::Vec3f>(int)>& mesh_at) {
  const std::vector<int> hold = cap.holdout_cameras();
  if (hold.empty()) return {};
  const auto slot = [&](int c) { return static_cast<size_t>(std::find(hold.begin(), hold.end(), c) - hold.begin()); };
  const auto per_view = view_jaccard(cap, hold, [&](int c, int t) {
    return holdout_masks[static_cast<size_t>(t) * hold.size() + slot(c)];
  }, topology, mesh_at);
  std::vector<double> out;
  for (const auto& v : per_view) {
    double sum = 0;
    for (double j : v) sum += j;
    out.push_back(sum / static_cast<double>(hold.size()));
  }
  return out;
}

}  // namespace tt::pipeline
