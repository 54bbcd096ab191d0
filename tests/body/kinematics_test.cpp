// Hand-checkable forward kinematics (Eq. 1) and linear blend skinning (Eq. 2) cases.
#include <cmath>

#include <gtest/gtest.h>

#include "core/body/skeleton.hpp"
#include "core/body/skinning.hpp"
#include "core/util/error.hpp"

using namespace tt::body;
using tt::geometry::Vec3f;

namespace {

// A two-bone arm in the x-y plane: shoulder at the origin, upper arm 1 m along +x, forearm 1 m
// further; both bend about z.
Skeleton two_bone_arm() {
  Skeleton s;
  Bone upper;
  upper.name = "upper";
  upper.dofs = {{DofType::kRotation, 2, -180, 180}};
  upper.tip = {1, 0, 0};
  Bone fore;
  fore.name = "fore";
  fore.parent = 0;
  fore.rest_offset(0, 3) = 1.0;
  fore.dofs = {{DofType::kRotation, 2, 0, 150}};
  fore.tip = {1, 0, 0};
  s.bones = {upper, fore};
  return s;
}

SkinWeights weights(const std::vector<std::vector<std::pair<int, float>>>& w) {
  SkinWeights out;
  for (const auto& v : w) {
    std::array<int, kMaxInfluences> b{-1, -1, -1, -1};
    std::array<float, kMaxInfluences> x{0, 0, 0, 0};
    for (size_t i = 0; i < v.size(); ++i) b[i] = v[i].first, x[i] = v[i].second;
    out.bone.push_back(b);
    out.weight.push_back(x);
  }
  return out;
}

}  // namespace

TEST(Kinematics, TwoBoneArmNinetyDegreeElbow) {
  const Skeleton s = two_bone_arm();
  s.validate("arm");
  Eigen::VectorXd th(2);
  th << 0, 90;
  auto M = forward_kinematics(s, th);
  auto j = joint_positions(s, M);
  auto t = tip_positions(s, M);
  EXPECT_TRUE(j[0].isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(j[1].isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_LT((t[1] - Eigen::Vector3d(1, 1, 0)).norm(), 1e-12);  // forearm points up (+y)
  // Shoulder 90 as well: the upper arm points +y and the forearm -x.
  th << 90, 90;
  M = forward_kinematics(s, th);
  j = joint_positions(s, M);
  t = tip_positions(s, M);
  EXPECT_LT((j[1] - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((t[1] - Eigen::Vector3d(-1, 1, 0)).norm(), 1e-12);
  // M_b = M_parent T_b R_b literally.
  EXPECT_TRUE(M[1].isApprox(M[0] * s.bones[1].rest_offset * dof_transform(s.bones[1].dofs[0], 90.0)));
}

TEST(Kinematics, RootTranslationAndDofOrder) {
  Skeleton s;
  Bone r;
  r.name = "root";
  r.dofs = {{DofType::kTranslation, 0}, {DofType::kTranslation, 2}, {DofType::kRotation, 2}, {DofType::kRotation, 0}};
  r.tip = {0, 1, 0};
  s.bones = {r};
  Eigen::VectorXd th(4);
  th << 0.5, 2.0, 90, 90;
  // R = T(0.5,0,2) Rz(90) Rx(90): Rx maps y to z, then Rz leaves z: tip = (0.5, 0, 3).
  const auto t = tip_positions(s, forward_kinematics(s, th));
  EXPECT_LT((t[0] - Eigen::Vector3d(0.5, 0, 3)).norm(), 1e-12);
  EXPECT_EQ(s.dof_names()[3], "root.rx");
  EXPECT_EQ(s.dof_offset(0), 0);
}

TEST(Kinematics, ClampAndValidate) {
  Skeleton s = two_bone_arm();
  Eigen::VectorXd th(2);
  th << 200, -5;
  const auto c = s.clamp(th);
  EXPECT_DOUBLE_EQ(c[0], 180);
  EXPECT_DOUBLE_EQ(c[1], 0);
  s.bones[1].parent = 1;
  EXPECT_THROW(s.validate("bad"), tt::InputError);
}

TEST(Skinning, BlendAtTheElbow) {
  SkinnedModel m;
  m.skeleton = two_bone_arm();
  // Vertices: on the upper arm, at the elbow, on the forearm (rigid), on the forearm blended.
  m.rest.vertices = {{0.5f, 0.1f, 0}, {1.0f, 0, 0}, {1.5f, 0, 0}, {1.5f, 0, 0}};
  m.rest.triangles = {{0, 1, 2}};
  m.weights = weights({{{0, 1.f}}, {{0, 0.5f}, {1, 0.5f}}, {{1, 1.f}}, {{0, 0.5f}, {1, 0.5f}}});
  Eigen::VectorXd th(2);
  th << 0, 90;
  const auto H = skinning_transforms(m.skeleton, forward_kinematics(m.skeleton, th));
  const auto v = skin_vertices(m.rest.vertices, m.weights, H);
  EXPECT_LT((v[0] - Vec3f(0.5f, 0.1f, 0)).norm(), 1e-6f);    // bone 0 did not move
  EXPECT_LT((v[1] - Vec3f(1.0f, 0, 0)).norm(), 1e-6f);       // the elbow centre stays
  EXPECT_LT((v[2] - Vec3f(1.0f, 0.5f, 0)).norm(), 1e-6f);    // rotated 90° about the elbow
  EXPECT_LT((v[3] - Vec3f(1.25f, 0.25f, 0)).norm(), 1e-6f);  // half-way blend of the two
  // pose_mesh gives the same positions plus normals.
  const auto pm = pose_mesh(m, th);
  EXPECT_LT((pm.vertices[3] - v[3]).norm(), 1e-6f);
  EXPECT_EQ(pm.normals.size(), pm.vertices.size());
  // Rest pose: identity.
  const auto v0 = skin_vertices(m.rest.vertices, m.weights,
                                skinning_transforms(m.skeleton, forward_kinematics(m.skeleton, m.skeleton.zero_pose())));
  for (size_t k = 0; k < v0.size(); ++k) EXPECT_LT((v0[k] - m.rest.vertices[k]).norm(), 1e-6f);
}

TEST(Skinning, UnposeInvertsEq2) {
  const Skeleton s = two_bone_arm();
  std::vector<Vec3f> rest = {{0.5f, 0.1f, 0.2f}, {1.0f, -0.1f, 0}, {1.5f, 0.05f, -0.1f}, {1.7f, 0, 0.1f}};
  const auto w = weights({{{0, 1.f}}, {{0, 0.6f}, {1, 0.4f}}, {{1, 1.f}}, {{0, 0.3f}, {1, 0.7f}}});
  Eigen::VectorXd th(2);
  th << 30, 60;
  const auto posed = skin_vertices(rest, w, skinning_transforms(s, forward_kinematics(s, th)));
  const auto back = unpose_vertices(s, posed, w, th);
  for (size_t k = 0; k < rest.size(); ++k) EXPECT_LT((back[k] - rest[k]).norm(), 1e-5f) << k;
  EXPECT_FLOAT_EQ(w.of(1, 1), 0.4f);
  EXPECT_FLOAT_EQ(w.of(0, 1), 0.0f);
}
