// Limb proxies: the limb bones that run outside a model's surface get closed capsules, rigid to
// their bone, and no bone the surface covers gets one.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/limb_proxy.hpp"

using namespace tt::body;
using tt::geometry::Vec3f;

namespace {

/// A closed box (outward triangles) around the trunk joints of skeleton s at rest: the model of
/// a subject whose arms and legs were all carved away.
SkinnedModel trunk_only(const Skeleton& s) {
  const auto M = forward_kinematics(s, s.zero_pose());
  const auto J = joint_positions(s, M);
  tt::geometry::Box3 box;
  for (const char* name : {"root", "back", "thorax", "neck"}) box.extend(J[static_cast<size_t>(s.bone_index(name))].cast<float>());
  box.lo -= Vec3f::Constant(0.08f);
  box.hi += Vec3f::Constant(0.08f);
  SkinnedModel m;
  m.skeleton = s;
  for (int i = 0; i < 8; ++i)
    m.rest.vertices.push_back({i & 1 ? box.hi.x() : box.lo.x(), i & 2 ? box.hi.y() : box.lo.y(), i & 4 ? box.hi.z() : box.lo.z()});
  m.rest.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                      {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  const int root = s.bone_index("root");
  for (size_t k = 0; k < 8; ++k) {
    m.weights.bone.push_back({root, -1, -1, -1});
    m.weights.weight.push_back({1.f, 0.f, 0.f, 0.f});
  }
  return m;
}

bool has(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

TEST(LimbProxy, EveryLimbOutsideTheSurfaceAndNoTrunkBone) {
  const SkinnedModel m = trunk_only(default_skeleton());
  ASSERT_GT(signed_volume(m.rest), 0.0);
  const auto proxies = missing_limbs(m, m.skeleton.zero_pose());
  const auto names = proxy_bone_names(m.skeleton, proxies);
  for (const char* limb : {"humerus_l", "humerus_r", "radius_l", "radius_r", "femur_l", "femur_r", "tibia_l", "tibia_r"})
    EXPECT_TRUE(has(names, limb)) << limb;
  for (const char* inside : {"root", "back", "thorax"}) EXPECT_FALSE(has(names, inside)) << inside;
  for (const auto& p : proxies) {
    EXPECT_GE(p.radius_m, 0.02);
    EXPECT_LE(p.radius_m, 0.05);
    EXPECT_GE(p.from, 0.0);
    EXPECT_LT(p.from, 1.0);
  }
  // A forearm starts at the elbow, far outside the trunk: its capsule runs from the joint.
  for (const auto& p : proxies) {
    if (m.skeleton.bones[static_cast<size_t>(p.bone)].name == "radius_l") {
      EXPECT_EQ(p.from, 0.0);
    }
  }
}

TEST(LimbProxy, CapsulesAreClosedRigidAndCoverTheirBones) {
  const SkinnedModel m = trunk_only(default_skeleton());
  const auto proxies = missing_limbs(m, m.skeleton.zero_pose());
  const SkinnedModel px = with_limb_proxies(m, proxies);
  ASSERT_GT(px.rest.vertices.size(), m.rest.vertices.size());
  ASSERT_EQ(px.weights.size(), px.rest.vertices.size());
  const auto topo = tt::geometry::analyse_topology(px.rest);
  EXPECT_TRUE(topo.closed);
  EXPECT_TRUE(topo.manifold);
  EXPECT_EQ(topo.components, 1 + static_cast<int>(proxies.size()));
  EXPECT_GT(signed_volume(px.rest), signed_volume(m.rest));  // outward capsules add volume
  // Nothing is missing once the capsules are there.
  EXPECT_TRUE(missing_limbs(px, px.skeleton.zero_pose()).empty());
  // Every capsule vertex follows its bone alone: posed with a bent elbow, it is H_b v̂.
  Eigen::VectorXd theta = px.skeleton.zero_pose();
  const int elbow = px.skeleton.bone_index("radius_l");
  theta[px.skeleton.dof_offset(elbow)] = 60.0;
  const auto H = skinning_transforms(px.skeleton, forward_kinematics(px.skeleton, theta));
  const auto posed = skin_vertices(px.rest.vertices, px.weights, H);
  int checked = 0;
  for (size_t k = m.rest.vertices.size(); k < px.rest.vertices.size(); ++k) {
    EXPECT_FLOAT_EQ(px.weights.weight[k][0], 1.f);
    if (px.weights.bone[k][0] != elbow) continue;
    const Eigen::Vector3d want = (H[static_cast<size_t>(elbow)] * px.rest.vertices[k].cast<double>().homogeneous()).head<3>();
    EXPECT_LT((posed[k].cast<double>() - want).norm(), 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 50);
  // Posed, the capsules still cover their bones: the test at a pose finds nothing missing.
  EXPECT_TRUE(missing_limbs(px, theta).empty());
}

TEST(LimbProxy, ACoveredModelGetsNone) {
  const SkinnedModel m = trunk_only(default_skeleton());
  const SkinnedModel px = with_limb_proxies(m, missing_limbs(m, m.skeleton.zero_pose()));
  EXPECT_TRUE(missing_limbs(px, px.skeleton.zero_pose()).empty());
  const SkinnedModel same = with_limb_proxies(px, {});
  EXPECT_EQ(same.rest.vertices.size(), px.rest.vertices.size());
}
