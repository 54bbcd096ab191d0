#include "core/body/rig_tools.hpp"

#include <algorithm>

namespace tt::body {

Skeleton skeleton_from_joints(const std::vector<std::string>& names, const std::vector<int>& parents,
                              const std::vector<Eigen::Vector3d>& heads, const std::vector<Eigen::Vector3d>& tails) {
  Skeleton s;
  for (size_t b = 0; b < names.size(); ++b) {
    Bone bone;
    bone.name = names[b];
    bone.parent = parents[b];
    bone.rest_offset.topRightCorner<3, 1>() = parents[b] < 0 ? heads[b] : Eigen::Vector3d(heads[b] - heads[parents[b]]);
    if (parents[b] < 0)
      for (int a = 0; a < 3; ++a) bone.dofs.push_back({DofType::kTranslation, a});
    for (int a = 2; a >= 0; --a) bone.dofs.push_back({DofType::kRotation, a});
    bone.tip = tails[b] - heads[b];
    s.bones.push_back(bone);
  }
  s.validate("rig");
  return s;
}

void set_influences(SkinWeights& w, size_t k, std::vector<std::pair<double, int>> list) {
  list.erase(std::remove_if(list.begin(), list.end(), [](const auto& p) { return !(p.first > 0); }), list.end());
  std::sort(list.begin(), list.end(),
            [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  if (list.size() > static_cast<size_t>(kMaxInfluences)) list.resize(kMaxInfluences);
  w.bone[k] = {-1, -1, -1, -1};
  w.weight[k] = {0, 0, 0, 0};
  if (list.empty()) return;
  double sum = 0;
  for (const auto& p : list) sum += p.first;
  float rest = 0;
  for (size_t i = 1; i < list.size(); ++i) {
    w.bone[k][i] = list[i].second;
    w.weight[k][i] = static_cast<float>(list[i].first / sum);
    rest += w.weight[k][i];
  }
  w.bone[k][0] = list[0].second;
  w.weight[k][0] = 1.0f - rest;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bone_segments(const Skeleton& s, const Eigen::VectorXd& theta) {
  const auto M = forward_kinematics(s, theta);
  const auto j = joint_positions(s, M);
  const auto t = tip_positions(s, M);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (size_t b = 0; b < j.size(); ++b) out.push_back({j[b], t[b]});
  return out;
}

}  // namespace tt::body
