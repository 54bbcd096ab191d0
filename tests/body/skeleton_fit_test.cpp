// Skeleton fitting (Sec. 3.1.1) and the studio's IK: hand cases, a synthetic round trip, and the
// MakeHuman acceptance (auto guess + IK against the rig's own joints).
#include <cmath>

#include <gtest/gtest.h>

#include "core/body/bone_heat.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/body/rigged_body.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"

using namespace tt::body;

namespace {
bool within_limits(const Skeleton& s, const Eigen::VectorXd& th, std::string* which = nullptr) {
  int k = 0;
  for (const auto& b : s.bones)
    for (const auto& d : b.dofs) {
      if (th[k] < d.lo - 1e-9 || th[k] > d.hi + 1e-9) {
        if (which) *which = b.name + "." + d.name() + " = " + std::to_string(th[k]);
        return false;
      }
      ++k;
    }
  return true;
}
}  // namespace

TEST(Ik, TwoBoneArmReachesTarget) {
  Skeleton s;
  Bone upper{"upper", -1, Eigen::Matrix4d::Identity(), {{DofType::kRotation, 2, -90, 90}}, {1, 0, 0}};
  Bone fore{"fore", 0, Eigen::Matrix4d::Identity(), {{DofType::kRotation, 2, 0, 150}}, {1, 0, 0}};
  fore.rest_offset(0, 3) = 1;
  s.bones = {upper, fore};
  IkOptions o;
  o.move_tip = true;
  o.stay_weight = 1e-4;
  const Eigen::VectorXd th = ik_move_joint(s, Eigen::VectorXd::Zero(2), 1, {1, 1, 0}, o);
  const auto t = tip_positions(s, forward_kinematics(s, th));
  EXPECT_LT((t[1] - Eigen::Vector3d(1, 1, 0)).norm(), 1e-3) << th.transpose();
  EXPECT_NEAR(th[0], 0, 0.5);
  EXPECT_NEAR(th[1], 90, 0.5);  // the 90° elbow
  // Out of reach and against the elbow limit: stays within limits, gets as close as it can.
  const Eigen::VectorXd th2 = ik_move_joint(s, Eigen::VectorXd::Zero(2), 1, {3, -1, 0}, o);
  EXPECT_TRUE(within_limits(s, th2));
}

TEST(Ik, DragWristOfDefaultSkeleton) {
  const Skeleton s = default_skeleton();
  const Eigen::VectorXd a = a_pose(s);
  const int radius = s.bone_index("radius_l");
  const auto M = forward_kinematics(s, a);
  const Eigen::Vector3d wrist = target_point(s, M, {"w", radius, true, {}, 1});
  const Eigen::Vector3d goal = wrist + Eigen::Vector3d(0, -0.12, 0.08);  // forwards and up
  IkOptions o;
  o.move_tip = true;
  o.pinned = foot_bones(s);
  const Eigen::VectorXd th = ik_move_joint(s, a, radius, goal, o);
  const auto M2 = forward_kinematics(s, th);
  EXPECT_LT((target_point(s, M2, {"w", radius, true, {}, 1}) - goal).norm(), 0.005);
  std::string bad;
  EXPECT_TRUE(within_limits(s, th, &bad)) << bad;
  // Only the arm chain moved: the legs and the other arm keep their angles.
  for (const char* other : {"femur_l", "tibia_r", "humerus_r", "head"}) {
    const int b = s.bone_index(other);
    for (size_t k = 0; k < s.bones[b].dofs.size(); ++k) EXPECT_EQ(th[s.dof_offset(b) + k], a[s.dof_offset(b) + k]);
  }
}

TEST(Fit, RecoversScaledPosedSkeletonFromItsJoints) {
  const Skeleton base = default_skeleton();
  std::vector<Eigen::Vector3d> scales(base.bone_count(), Eigen::Vector3d::Constant(1.08));
  scales[base.bone_index("femur_l")].setConstant(1.15);
  scales[base.bone_index("femur_r")].setConstant(1.15);
  scales[base.bone_index("humerus_l")].setConstant(0.9);
  scales[base.bone_index("humerus_r")].setConstant(0.9);
  const Skeleton truth = scaled_skeleton(base, scales);
  Eigen::VectorXd th = a_pose(base);
  th[dof_index(base, "root", "tx")] = 0.1;
  th[dof_index(base, "root", "rz")] = 20;
  th[dof_index(base, "radius_l", "rx")] = 30;
  th[dof_index(base, "tibia_r", "rx")] = 15;
  const auto M = forward_kinematics(truth, th);
  std::vector<JointTarget> targets;
  for (int b = 0; b < truth.bone_count(); ++b) {
    targets.push_back({truth.bones[b].name, b, false, M[b].topRightCorner<3, 1>(), 1.0});
    if (truth.children(b).empty()) targets.push_back({truth.bones[b].name + "_tip", b, true, target_point(truth, M, {"", b, true, {}, 1}), 1.0});
  }
  FitOptions o;
  o.angle_prior = 1e-5;
  o.scale_prior = 1e-5;
  o.max_iterations = 200;
  const auto r = fit_skeleton_to_targets(base, targets, {}, o);
  std::printf("synthetic fit: mean %.2f mm, worst %.2f mm after %d iterations\n", 1e3 * r.mean_error_m,
              1e3 * r.max_error_m, r.iterations);
  EXPECT_LT(r.max_error_m, 0.005);
  EXPECT_TRUE(within_limits(r.skeleton, r.theta));
}

TEST(Fit, MakeHumanAPoseMatchesRigJoints) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  const RiggedBody mh = load_makehuman(MakeHumanFiles::in(tt::test::shared_data() / "makehuman"));
  const Skeleton base = default_skeleton();
  const auto r = fit_skeleton(base, mh.model.rest);
  std::string bad;
  EXPECT_TRUE(within_limits(r.skeleton, r.theta, &bad)) << bad;
  // Our joints against the cmu_mb rig's own joints (bone heads; the wrist is LeftHand's head, the
  // head top Head's tail). Clavicle origins are left out: CMU starts both clavicles at the neck
  // base, MakeHuman ~8 cm to the sides and front; toe tips have no rig joint.
  const Skeleton& rig = mh.model.skeleton;
  const auto Mr = forward_kinematics(rig, rig.zero_pose());
  const auto M = forward_kinematics(r.skeleton, r.theta);
  struct Pair {
    const char* ours;
    bool tip;
    const char* theirs;
    bool their_tip;
  };
  const std::vector<Pair> pairs = {
      {"root", false, "Hips", false},          {"thorax", false, "Spine1", false},     {"neck", false, "Neck", false},
      {"head", false, "Head", false},          {"head", true, "Head", true},           {"humerus_l", false, "LeftArm", false},
      {"radius_l", false, "LeftForeArm", false}, {"radius_l", true, "LeftHand", false}, {"femur_l", false, "LeftUpLeg", false},
      {"tibia_l", false, "LeftLeg", false},    {"foot_l", false, "LeftFoot", false},   {"humerus_r", false, "RightArm", false},
      {"radius_r", false, "RightForeArm", false}, {"radius_r", true, "RightHand", false}, {"femur_r", false, "RightUpLeg", false},
      {"tibia_r", false, "RightLeg", false},   {"foot_r", false, "RightFoot", false}};
  double sum = 0, worst = 0;
  std::string worst_name;
  for (const auto& p : pairs) {
    const Eigen::Vector3d a = target_point(r.skeleton, M, {"", require_bone(r.skeleton, p.ours), p.tip, {}, 1});
    const Eigen::Vector3d b = target_point(rig, Mr, {"", require_bone(rig, p.theirs), p.their_tip, {}, 1});
    const double e = (a - b).norm();
    double guess = -1;  // the automatic guess's own error, where it made a target for this point
    for (const auto& t : r.targets)
      if (t.bone == r.skeleton.bone_index(p.ours) && t.tip == p.tip) guess = (t.position - b).norm();
    std::printf("  %-10s%-4s vs %-12s %5.1f cm (guess %5.1f cm)\n", p.ours, p.tip ? "tip" : "", p.theirs, 100 * e,
                100 * guess);
    sum += e;
    if (e > worst) worst = e, worst_name = p.ours;
  }
  const double mean = sum / static_cast<double>(pairs.size());
  std::printf("skeleton fit on MakeHuman (A-pose): mean joint error %.2f cm, worst %.2f cm (%s); targets met to "
              "mean %.2f cm; %d LM iterations\n",
              100 * mean, 100 * worst, worst_name.c_str(), 100 * r.mean_error_m, r.iterations);
  EXPECT_LT(mean, 0.04);
  EXPECT_LT(worst, 0.08);

  // The paper's next step: bone heat in the fitted pose, then the rest mesh by the inverse of
  // Eq. 2; posing it by θ_pose gives the body back.
  const auto heat = bone_heat_weights(mh.model.rest, r.skeleton, r.theta);
  for (const auto& w : heat.report.warnings) std::printf("  %s\n", w.c_str());
  std::printf("default skeleton bone heat on MakeHuman: %.2f s, %d vertices without a visible bone\n",
              heat.report.seconds_visibility + heat.report.seconds_factor + heat.report.seconds_solve,
              heat.report.vertices_without_visible_bone);
  SkinnedModel model{r.skeleton, mh.model.rest, heat.weights};
  model.rest.vertices = unpose_vertices(r.skeleton, mh.model.rest.vertices, heat.weights, r.theta);
  const auto back = pose_mesh(model, r.theta);
  double worst_v = 0;
  for (size_t k = 0; k < back.vertices.size(); ++k)
    worst_v = std::max(worst_v, static_cast<double>((back.vertices[k] - mh.model.rest.vertices[k]).norm()));
  EXPECT_LT(worst_v, 1e-4);
}
