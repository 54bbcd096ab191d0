#include "core/body/joint_handles.hpp"

#include <map>

namespace tt::body {

namespace {

struct Names {
  const char* origin;
  const char* tip;
  const char* segment;
};

// The default skeleton's bones (without the side suffix).
const std::map<std::string, Names>& name_table() {
  static const std::map<std::string, Names> t = {
      {"root", {"pelvis", "pelvis_end", "pelvis"}},  {"back", {"lower_back", "spine", "lower_back"}},
      {"thorax", {"spine", "neck", "upper_back"}},   {"neck", {"neck", "head", "neck"}},
      {"head", {"head", "head_top", "head"}},        {"clavicle", {"clavicle", "shoulder", "clavicle"}},
      {"humerus", {"shoulder", "elbow", "upper_arm"}}, {"radius", {"elbow", "wrist", "forearm"}},
      {"femur", {"hip", "knee", "thigh"}},           {"tibia", {"knee", "ankle", "shin"}},
      {"foot", {"ankle", "toe", "foot"}},
  };
  return t;
}

// "humerus_l" -> ("humerus", "_l"); no side: ("head", "").
std::pair<std::string, std::string> split_side(const std::string& n) {
  if (n.size() > 2 && (n.ends_with("_l") || n.ends_with("_r"))) return {n.substr(0, n.size() - 2), n.substr(n.size() - 2)};
  return {n, ""};
}

bool same_point(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm() < 1e-9;
}

}  // namespace

std::string joint_name(const Skeleton& s, int bone, bool tip) {
  const std::string& n = s.bones[static_cast<size_t>(bone)].name;
  const auto [base, side] = split_side(n);
  const auto& t = name_table();
  auto it = t.find(base);
  if (it == t.end()) return tip ? n + "_end" : n;
  return std::string(tip ? it->second.tip : it->second.origin) + side;
}

std::string segment_name(const std::string& bone_name) {
  const auto [base, side] = split_side(bone_name);
  auto it = name_table().find(base);
  return it == name_table().end() ? bone_name : std::string(it->second.segment) + side;
}

std::vector<JointHandle> joint_handles(const Skeleton& s) {
  std::vector<JointHandle> out;
  std::vector<int> handle_of(s.bones.size(), -1);  // the handle at each bone's origin
  for (int b = 0; b < s.bone_count(); ++b) {
    const Bone& bone = s.bones[static_cast<size_t>(b)];
    int merged = -1;
    if (bone.parent >= 0) {
      // At its parent's origin (a zero offset), or at an earlier sibling's origin (same offset).
      if (bone.rest_offset.topRightCorner<3, 1>().norm() < 1e-9) merged = handle_of[static_cast<size_t>(bone.parent)];
      for (int c = 0; c < b && merged < 0; ++c)
        if (s.bones[static_cast<size_t>(c)].parent == bone.parent && same_point(s.bones[static_cast<size_t>(c)].rest_offset, bone.rest_offset))
          merged = handle_of[static_cast<size_t>(c)];
    }
    if (merged >= 0) {
      out[static_cast<size_t>(merged)].origins.push_back(b);
      handle_of[static_cast<size_t>(b)] = merged;
    } else {
      handle_of[static_cast<size_t>(b)] = static_cast<int>(out.size());
      out.push_back({joint_name(s, b, false), b, false, {b}});
    }
    if (s.children(b).empty()) out.push_back({joint_name(s, b, true), b, true, {}});
  }
  return out;
}

int find_handle(const Skeleton& s, const std::vector<JointHandle>& handles, const std::string& name) {
  for (size_t i = 0; i < handles.size(); ++i)
    if (handles[i].name == name) return static_cast<int>(i);
  const int b = s.bone_index(name);
  if (b < 0) return -1;
  for (size_t i = 0; i < handles.size(); ++i)
    if (!handles[i].tip)
      for (int o : handles[i].origins)
        if (o == b) return static_cast<int>(i);
  return -1;
}

Eigen::Vector3d handle_position(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M, const JointHandle& h) {
  const Eigen::Matrix4d& m = M[static_cast<size_t>(h.bone)];
  if (!h.tip) return m.topRightCorner<3, 1>();
  return m.topLeftCorner<3, 3>() * s.bones[static_cast<size_t>(h.bone)].tip + m.topRightCorner<3, 1>();
}

std::vector<int> ik_chain(const Skeleton& s, const JointHandle& h) {
  const int first = h.tip ? h.bone : s.bones[static_cast<size_t>(h.bone)].parent;
  if (first < 0) return {};  // the root's origin
  if (first == 0) return {0};  // a joint on the root (a hip): the pelvis turns
  std::vector<int> chain;
  for (int b = first; b > 0; b = s.bones[static_cast<size_t>(b)].parent) {
    if (b != first && s.children(b).size() > 1) break;  // where the skeleton branches
    chain.push_back(b);
  }
  return chain;
}

}  // namespace tt::body
