// The shipped default skeleton: Table 1 structure, table frame, derivation from CMU subject 01.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/body/asf_amc.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

using namespace tt::body;

namespace {
const std::vector<std::string> kBones = {"root",      "back",       "thorax",    "neck",     "head",    "clavicle_l",
                                         "humerus_l", "radius_l",   "clavicle_r", "humerus_r", "radius_r", "femur_l",
                                         "tibia_l",   "foot_l",     "femur_r",   "tibia_r",  "foot_r"};

struct Lim {
  const char* dof;
  double lo, hi;
};
// Table 1 of the paper (one side as printed; the other side is its mirror image (-hi, -lo)
// for the freedoms that mirror), neck and head from CMU's ASF.
const std::map<std::string, std::vector<Lim>> kTable1 = {
    {"back", {{"rx", -20, 45}, {"ry", -30, 30}, {"rz", -30, 30}}},
    {"thorax", {{"rx", -20, 45}, {"ry", -30, 30}, {"rz", -30, 30}}},
    {"neck", {{"rx", -20, 45}, {"ry", -30, 30}, {"rz", -30, 30}}},
    {"head", {{"rx", -20, 45}, {"ry", -30, 30}, {"rz", -30, 30}}},
    {"clavicle", {{"ry", -10, 20}, {"rz", -20, 0}}},
    {"humerus", {{"rx", -60, 90}, {"rz", -90, 90}}},
    {"radius", {{"rx", 0.01, 170}}},
    {"femur", {{"rx", -160, 20}, {"rz", -70, 60}}},
    {"tibia", {{"rx", 0.01, 170}}},
    {"foot", {}},
};
}  // namespace

TEST(DefaultSkeleton, Table1Structure) {
  const Skeleton s = default_skeleton();
  ASSERT_EQ(s.bone_count(), static_cast<int>(kBones.size()));
  for (size_t i = 0; i < kBones.size(); ++i) EXPECT_EQ(s.bones[i].name, kBones[i]);
  EXPECT_EQ(s.dof_count(), 34);
  EXPECT_EQ(s.bones[0].dofs.size(), 6u);
  EXPECT_EQ(s.bones[s.bone_index("femur_l")].parent, 0);
  EXPECT_EQ(s.bones[s.bone_index("clavicle_r")].parent, s.bone_index("thorax"));
  EXPECT_EQ(s.bones[s.bone_index("head")].parent, s.bone_index("neck"));
  for (int b = 1; b < s.bone_count(); ++b) {
    std::string n = s.bones[b].name;
    if (n.size() > 2 && n[n.size() - 2] == '_') n.resize(n.size() - 2);
    const auto& want = kTable1.at(n);
    ASSERT_EQ(s.bones[b].dofs.size(), want.size()) << s.bones[b].name;
    for (const auto& w : want) {
      const int k = dof_index(s, s.bones[b].name, w.dof);
      ASSERT_GE(k, 0) << s.bones[b].name << "." << w.dof;
      const Dof& d = s.bones[b].dofs[k - s.dof_offset(b)];
      const bool same = d.lo == w.lo && d.hi == w.hi;
      const bool mirror = d.lo == -w.hi && d.hi == -w.lo;
      EXPECT_TRUE(same || mirror) << s.bones[b].name << "." << w.dof << " [" << d.lo << ", " << d.hi << "]";
    }
  }
  EXPECT_EQ(require_bone(s, "tibia_r"), s.bone_index("tibia_r"));
  EXPECT_THROW(require_bone(s, "tail", "test"), tt::InputError);
  const auto feet = foot_bones(s);
  ASSERT_EQ(feet.size(), 2u);
  EXPECT_EQ(s.bones[feet[0]].name, "foot_l");
  EXPECT_EQ(s.bones[feet[1]].name, "foot_r");
}

TEST(DefaultSkeleton, TableFrameRestPose) {
  const Skeleton s = default_skeleton();
  const auto M = forward_kinematics(s, s.zero_pose());
  const auto j = joint_positions(s, M);
  const auto t = tip_positions(s, M);
  auto at = [&](const char* n) { return j[s.bone_index(n)]; };
  // Feet on z = 0 (toe tips), pelvis over the origin, z up, the subject's left at +x.
  const double toe = std::min(t[s.bone_index("foot_l")].z(), t[s.bone_index("foot_r")].z());
  EXPECT_NEAR(toe, 0.0, 1e-12);
  EXPECT_NEAR(j[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(j[0].y(), 0.0, 1e-12);
  EXPECT_GT(j[0].z(), 0.8);
  EXPECT_GT(at("head").z(), at("neck").z());
  EXPECT_GT(at("neck").z(), at("thorax").z());
  EXPECT_GT(at("humerus_l").x(), 0.1);
  EXPECT_LT(at("humerus_r").x(), -0.1);
  EXPECT_GT(at("femur_l").x(), 0.0);
  // Facing -y: the toes lie in front (-y) of the ankles.
  EXPECT_LT(t[s.bone_index("foot_l")].y(), at("foot_l").y() - 0.1);
  // T-pose: the upper arm is horizontal and points outwards.
  const Eigen::Vector3d arm = (t[s.bone_index("humerus_l")] - at("humerus_l")).normalized();
  EXPECT_GT(arm.x(), 0.99);
  // Stature of CMU subject 01 (head tip) is that of an adult.
  const double top = t[s.bone_index("head")].z();
  EXPECT_GT(top, 1.5);
  EXPECT_LT(top, 1.95);
  std::printf("default skeleton: pelvis %.3f m, head top %.3f m, shoulder width %.3f m\n", j[0].z(), top,
              (at("humerus_l") - at("humerus_r")).norm());
}

TEST(DefaultSkeleton, AssetIsDerivedFromCmuSubject01) {
  TT_REQUIRE_SHARED("cmu_mocap/01.asf");
  const auto asf = read_asf((tt::test::shared_data() / "cmu_mocap/01.asf").string());
  const Skeleton derived = make_default_skeleton(asf);
  const Skeleton shipped = default_skeleton();
  ASSERT_EQ(derived.bone_count(), shipped.bone_count());
  for (int b = 0; b < derived.bone_count(); ++b) {
    EXPECT_TRUE(derived.bones[b].rest_offset.isApprox(shipped.bones[b].rest_offset, 1e-12)) << derived.bones[b].name;
    EXPECT_LT((derived.bones[b].tip - shipped.bones[b].tip).norm(), 1e-12);
  }
  // Bone lengths are CMU's: femur = lfemur, back = lowerback + upperback, neck = lower + upper neck.
  const auto t = tip_positions(shipped, forward_kinematics(shipped, shipped.zero_pose()));
  const auto j = joint_positions(shipped, forward_kinematics(shipped, shipped.zero_pose()));
  auto len = [&](const char* n) { return (t[shipped.bone_index(n)] - j[shipped.bone_index(n)]).norm(); };
  auto cmu_len = [&](const char* n) { return asf.asf_bones[asf.skeleton.bone_index(n)].length_m; };
  EXPECT_NEAR(len("femur_l"), cmu_len("lfemur"), 1e-9);
  EXPECT_NEAR(len("tibia_r"), cmu_len("rtibia"), 1e-9);
  EXPECT_NEAR(len("radius_l"), cmu_len("lradius"), 1e-9);
  // Folded bones: the chain lowerback+upperback is not straight, so compare against CMU joints.
  const auto Mc = forward_kinematics(asf.skeleton, asf.skeleton.zero_pose());
  const auto jc = joint_positions(asf.skeleton, Mc);
  EXPECT_NEAR(len("back"), (jc[asf.skeleton.bone_index("thorax")] - jc[asf.skeleton.bone_index("lowerback")]).norm(), 1e-9);
  EXPECT_NEAR(len("neck"), (jc[asf.skeleton.bone_index("head")] - jc[asf.skeleton.bone_index("lowerneck")]).norm(), 1e-9);
}

TEST(DefaultSkeleton, CmuMotionTransfersThroughKeptFreedoms) {
  // The kept freedoms act exactly as CMU's: with only Table 1 freedoms moving (others 0), the
  // default skeleton's joints equal the CMU skeleton's joints in the table frame.
  TT_REQUIRE_SHARED("cmu_mocap/01.asf");
  const auto asf = read_asf((tt::test::shared_data() / "cmu_mocap/01.asf").string());
  const Skeleton& cs = asf.skeleton;
  const Skeleton s = default_skeleton();
  Eigen::VectorXd tc = cs.zero_pose(), td = s.zero_pose();
  const std::vector<std::pair<const char*, const char*>> pairs = {
      {"back", "lowerback"}, {"thorax", "thorax"}, {"humerus_l", "lhumerus"}, {"radius_l", "lradius"},
      {"clavicle_r", "rclavicle"}, {"femur_l", "lfemur"}, {"tibia_r", "rtibia"}, {"head", "head"}};
  double v = 7.0;
  for (const auto& [ours, theirs] : pairs) {
    const int b = s.bone_index(ours), c = cs.bone_index(theirs);
    for (size_t k = 0; k < s.bones[b].dofs.size(); ++k) {
      const int kc = dof_index(cs, theirs, s.bones[b].dofs[k].name());
      ASSERT_GE(kc, 0);
      tc[kc] = v;
      td[s.dof_offset(b) + static_cast<int>(k)] = v;
      v = -1.3 * v + 3.0;
    }
    (void)c;
  }
  const auto jc = joint_positions(cs, forward_kinematics(cmu_skeleton_in_table_frame(cs), tc));
  const auto jd = joint_positions(s, forward_kinematics(s, td));
  const Eigen::Vector3d shift = jd[0] - jc[0];
  for (const auto& [ours, theirs] : std::vector<std::pair<const char*, const char*>>{
           {"radius_l", "lradius"}, {"foot_l", "lfoot"}, {"foot_r", "rfoot"}, {"head", "head"}, {"radius_r", "rradius"}})
    EXPECT_LT((jd[s.bone_index(ours)] - jc[cs.bone_index(theirs)] - shift).norm(), 1e-9) << ours;
}

TEST(DefaultSkeleton, APoseLowersArms) {
  const Skeleton s = default_skeleton();
  const Eigen::VectorXd a = a_pose(s);
  EXPECT_TRUE(s.clamp(a).isApprox(a));
  const auto M = forward_kinematics(s, a);
  const auto j = joint_positions(s, M);
  const auto t = tip_positions(s, M);
  for (const char* arm : {"humerus_l", "humerus_r"}) {
    const int b = s.bone_index(arm);
    const Eigen::Vector3d d = (t[b] - j[b]).normalized();
    EXPECT_NEAR(std::asin(-d.z()) * 180 / M_PI, 45.0, 0.5) << arm;
    EXPECT_LT(std::abs(d.y()), 0.1) << arm;  // stays near the frontal plane
    EXPECT_GT(std::abs(d.x()), 0.6) << arm;  // away from the body
  }
  EXPECT_GT(t[s.bone_index("radius_l")].x(), j[s.bone_index("humerus_l")].x());
}

TEST(DefaultSkeleton, JsonRoundTrip) {
  const Skeleton s = default_skeleton();
  const Skeleton r = skeleton_from_json(skeleton_to_json(s), "roundtrip");
  ASSERT_EQ(r.dof_count(), s.dof_count());
  const Eigen::VectorXd a = a_pose(s);
  const auto p = pose_from_json(r, pose_to_json(s, a), "pose");
  EXPECT_TRUE(p.isApprox(a));
  const auto m1 = forward_kinematics(s, a), m2 = forward_kinematics(r, p);
  for (size_t i = 0; i < m1.size(); ++i) EXPECT_TRUE(m1[i].isApprox(m2[i], 1e-12));
}

// The two arm freedoms added to a fitted skeleton: four more, within 20 degrees, zero in the
// returned pose, which poses every joint exactly where the original pose did; added once only.
TEST(DefaultSkeleton, ArmFreedomsAddTheElbowsSideBendAndTheClaviclesRoll) {
  const tt::body::Skeleton s = tt::body::default_skeleton();
  Eigen::VectorXd theta = s.zero_pose();
  for (int i = 0; i < theta.size(); ++i) theta[i] = 0.37 * ((i * 7) % 11) - 1.5;  // some pose within most limits
  theta = s.clamp(theta);
  const auto [x, xt] = tt::body::with_arm_freedoms(s, theta);
  ASSERT_EQ(x.dof_count(), 38);
  ASSERT_EQ(xt.size(), 38);
  const auto names = x.dof_names();
  for (const char* n : {"radius_l.rz", "radius_r.rz", "clavicle_l.rx", "clavicle_r.rx"}) {
    const auto it = std::find(names.begin(), names.end(), n);
    ASSERT_NE(it, names.end()) << n;
    const auto k = it - names.begin();
    EXPECT_EQ(xt[k], 0.0) << n;
    EXPECT_EQ(x.lower_limits()[k], -20.0) << n;
    EXPECT_EQ(x.upper_limits()[k], 20.0) << n;
  }
  const auto a = tt::body::joint_positions(s, tt::body::forward_kinematics(s, theta));
  const auto b = tt::body::joint_positions(x, tt::body::forward_kinematics(x, xt));
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-12) << s.bones[i].name;
  EXPECT_EQ(tt::body::with_arm_freedoms(x, xt).first.dof_count(), 38) << "added once only";
}
