// The skeleton fit's hips and knees on a body whose legs are shorter than Winter's table
// allows: MakeHuman with everything below its crotch squeezed to 60% of its height. Winter's
// 0.53 H would put the hips 18 cm above the rig's; they are placed from the crotch instead.
// MakeHuman as it is keeps Winter's heights (its crotch lies where his table expects it).
#include <cstdio>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

// Heights below z_c scaled by s, those above lowered by the same amount as z_c.
double squeeze(double z, double z_c, double s) { return z < z_c ? s * z : z - (1 - s) * z_c; }

// The largest distance between our hip / knee joints and the rig's, both sides.
double worst_leg_joint_m(double leg_scale) {
  const synth::Subject s = synth::load_subject(synth::SubjectKind::kMakeHuman, test::shared_data());
  constexpr double kCrotch = 0.77;  // MakeHuman's thighs part about here (1.69 m tall)
  geometry::Mesh mesh = body::pose_mesh(s.model, s.base_pose);
  for (auto& v : mesh.vertices) v.z() = static_cast<float>(squeeze(v.z(), kCrotch, leg_scale));
  const body::FitResult fit = body::fit_skeleton(body::default_skeleton(), mesh);
  const auto ours = body::joint_positions(fit.skeleton, body::forward_kinematics(fit.skeleton, fit.theta));
  const auto theirs = body::joint_positions(s.model.skeleton, body::forward_kinematics(s.model.skeleton, s.base_pose));
  double worst = 0;
  for (auto [name, role] : {std::pair{"femur", synth::BoneRole::kFemur}, std::pair{"tibia", synth::BoneRole::kTibia}})
    for (int side = 0; side < 2; ++side) {
      const int b = fit.skeleton.bone_index(std::string(name) + (side == 0 ? "_l" : "_r"));
      const int r = synth::find_bone(s.model.skeleton, role, side == 0 ? +1 : -1);
      EXPECT_GE(b, 0);
      EXPECT_GE(r, 0);
      if (b < 0 || r < 0) return 1e9;
      Eigen::Vector3d t = theirs[static_cast<size_t>(r)];
      t.z() = squeeze(t.z(), kCrotch, leg_scale);
      const double d = (ours[static_cast<size_t>(b)] - t).norm();
      std::printf("legs x%.1f: %s %s %.1f cm off (height %.1f cm)\n", leg_scale, name, side == 0 ? "left" : "right",
                  100 * d, 100 * (ours[static_cast<size_t>(b)].z() - t.z()));
      worst = std::max(worst, d);
    }
  return worst;
}

}  // namespace

TEST(LegFit, ShortLegsPutTheHipsAboveTheCrotch) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  EXPECT_LT(worst_leg_joint_m(1.0), 0.045);
  EXPECT_LT(worst_leg_joint_m(0.6), 0.045);
}
