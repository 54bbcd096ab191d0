// Loaders of real skinned bodies: MakeHuman (obj + mhskel + mhw) and glTF (CesiumMan).
#include <gtest/gtest.h>

#include "core/body/rigged_body.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"

using namespace tt::body;

namespace {
void expect_valid(const RiggedBody& b) {
  const auto& m = b.model;
  ASSERT_EQ(m.weights.size(), m.rest.vertices.size());
  for (size_t k = 0; k < m.weights.size(); ++k) {
    float s = 0;
    for (int i = 0; i < kMaxInfluences; ++i) {
      s += m.weights.weight[k][i];
      ASSERT_LT(m.weights.bone[k][i], m.skeleton.bone_count());
    }
    ASSERT_NEAR(s, 1.f, 1e-6f) << k;
  }
  // Standing in the table frame: feet on z = 0, taller than wide.
  const auto box = tt::geometry::bounding_box(m.rest.vertices);
  EXPECT_NEAR(box.lo.z(), 0.f, 1e-5f);
  EXPECT_GT(box.size().z(), 1.0f);
  EXPECT_LT(box.size().z(), 2.2f);
  // The zero pose reproduces the rest mesh; a pose moves it.
  const auto p0 = pose_mesh(m, m.skeleton.zero_pose());
  for (size_t k = 0; k < p0.vertices.size(); k += 97) EXPECT_LT((p0.vertices[k] - m.rest.vertices[k]).norm(), 1e-4f);
}
}  // namespace

TEST(RiggedBody, MakeHuman) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  const auto b = load_makehuman(MakeHumanFiles::in(tt::test::shared_data() / "makehuman"));
  EXPECT_EQ(b.model.rest.vertices.size(), 13380u);
  EXPECT_EQ(b.model.skeleton.bone_count(), 31);
  expect_valid(b);
  // MakeHuman's head joint is above its hips, the left arm at +x, the face towards -y.
  const auto j = joint_positions(b.model.skeleton, forward_kinematics(b.model.skeleton, b.model.skeleton.zero_pose()));
  EXPECT_GT(j[b.model.skeleton.bone_index("Head")].z(), j[b.model.skeleton.bone_index("Hips")].z() + 0.5);
  EXPECT_GT(j[b.model.skeleton.bone_index("LeftArm")].x(), 0.1);
  EXPECT_LT(tip_positions(b.model.skeleton, forward_kinematics(b.model.skeleton, b.model.skeleton.zero_pose()))
                [b.model.skeleton.bone_index("LeftFoot")].y(),
            j[b.model.skeleton.bone_index("LeftFoot")].y());
  // Bad input names the file.
  auto f = MakeHumanFiles::in(tt::test::shared_data() / "makehuman");
  f.group = "no-such-group";
  try {
    load_makehuman(f);
    FAIL();
  } catch (const tt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base.obj"), std::string::npos);
  }
}

TEST(RiggedBody, CesiumManGlb) {
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  const auto b = load_gltf_body(tt::test::shared_data() / "gltf_samples/CesiumMan.glb");
  EXPECT_EQ(b.model.rest.vertices.size(), 3273u);
  EXPECT_EQ(b.model.skeleton.bone_count(), 19);
  EXPECT_EQ(b.model.rest.uvs.size(), b.model.rest.vertices.size());
  ASSERT_FALSE(b.texture.empty());
  EXPECT_EQ(b.texture.type(), CV_8UC3);
  expect_valid(b);
  // Bending one joint moves only part of the body.
  Eigen::VectorXd th = b.model.skeleton.zero_pose();
  const int knee = b.model.skeleton.bone_count() - 2;
  th[b.model.skeleton.dof_offset(knee) + 2] = 40;  // its rx
  const auto p = pose_mesh(b.model, th);
  size_t moved = 0;
  for (size_t k = 0; k < p.vertices.size(); ++k) moved += (p.vertices[k] - b.model.rest.vertices[k]).norm() > 1e-3f;
  EXPECT_GT(moved, 10u);
  EXPECT_LT(moved, p.vertices.size() / 2);
  std::printf("CesiumMan: %zu vertices, %zu triangles, %d joints, texture %dx%d, height %.2f m\n",
              b.model.rest.vertices.size(), b.model.rest.triangles.size(), b.model.skeleton.bone_count(), b.texture.cols,
              b.texture.rows, tt::geometry::bounding_box(b.model.rest.vertices).size().z());
  EXPECT_THROW(load_gltf_body(tt::test::shared_data() / "gltf_samples/missing.glb"), tt::InputError);
}
