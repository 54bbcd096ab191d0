#pragma once
// A small human skeleton built in the test (the default skeleton's bone names, table frame,
// z up, facing -y, left +x, T-pose at θ = 0), with deliberately tilted bone frames so that the
// generator cannot rely on axis-aligned rigs.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/body/skeleton.hpp"

namespace tt::test {

inline body::Skeleton small_human_skeleton() {
  struct B {
    std::string name;
    std::string parent;
    Eigen::Vector3d joint, tip;  // table frame, metres
    std::vector<int> rot_axes;   // rotational freedoms (axes of the bone frame)
    double lim;                  // symmetric limit, degrees
  };
  auto mirror = [](Eigen::Vector3d v) {
    v.x() = -v.x();
    return v;
  };
  std::vector<B> bones = {
      {"root", "", {0, 0, 0.98}, {0, 0, 0.98}, {}, 0},
      {"back", "root", {0, 0, 0.98}, {0, 0.01, 1.22}, {0, 1, 2}, 30},
      {"thorax", "back", {0, 0.01, 1.22}, {0, 0, 1.45}, {0, 1, 2}, 30},
      {"neck", "thorax", {0, 0, 1.45}, {0, -0.01, 1.56}, {0, 1, 2}, 30},
      {"head", "neck", {0, -0.01, 1.56}, {0, -0.01, 1.70}, {0, 1, 2}, 30},
  };
  for (int side : {1, -1}) {
    const std::string s = side > 0 ? "_l" : "_r";
    auto P = [&](double x, double y, double z) { return side > 0 ? Eigen::Vector3d(x, y, z) : mirror({x, y, z}); };
    bones.push_back({"clavicle" + s, "thorax", P(0.02, 0, 1.43), P(0.18, 0, 1.45), {1, 2}, 20});
    bones.push_back({"humerus" + s, "clavicle" + s, P(0.18, 0, 1.45), P(0.47, 0, 1.45), {0, 1, 2}, 120});
    bones.push_back({"radius" + s, "humerus" + s, P(0.47, 0, 1.45), P(0.72, 0, 1.45), {0, 2}, 150});
    bones.push_back({"femur" + s, "root", P(0.09, 0, 0.88), P(0.11, 0, 0.47), {0, 2}, 60});
    bones.push_back({"tibia" + s, "femur" + s, P(0.11, 0, 0.47), P(0.12, 0.01, 0.08), {0}, 120});
    bones.push_back({"foot" + s, "tibia" + s, P(0.12, 0.01, 0.08), P(0.13, -0.13, 0.02), {}, 0});
  }
  body::Skeleton sk;
  std::vector<Eigen::Matrix4d> global;
  for (size_t i = 0; i < bones.size(); ++i) {
    const B& b = bones[i];
    body::Bone bone;
    bone.name = b.name;
    bone.parent = b.parent.empty() ? -1 : sk.bone_index(b.parent);
    Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
    // Tilted frames (a different tilt per bone); the root keeps the table's axes.
    if (bone.parent >= 0)
      G.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
    G.topRightCorner<3, 1>() = b.joint;
    bone.rest_offset = bone.parent < 0 ? G : Eigen::Matrix4d(global[bone.parent].inverse() * G);
    bone.tip = G.topLeftCorner<3, 3>().transpose() * (b.tip - b.joint);
    if (bone.parent < 0) {
      for (int a = 0; a < 3; ++a) bone.dofs.push_back({body::DofType::kTranslation, a});
      for (int a = 0; a < 3; ++a) bone.dofs.push_back({body::DofType::kRotation, a});
    }
    for (int a : b.rot_axes) bone.dofs.push_back({body::DofType::kRotation, a, -b.lim, b.lim});
    global.push_back(G);
    sk.bones.push_back(bone);
  }
  return sk;
}

}  // namespace tt::test
