// The skeleton fit on a hull that lost one hand: MakeHuman in its A-pose with the right hand cut
// off (as a moving subject's initial hull loses it). Arms are of one length and a hull only
// shortens them, so the right arm is continued to the left one's length and its wrist lands
// near the rig's, not a hand's length up the forearm.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/subject.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

// The mesh without the triangles that lie wholly beyond the plane through `at` across `dir`,
// within 0.25 m of it (the hand, not the leg below it).
geometry::Mesh cut_beyond(const geometry::Mesh& m, const Eigen::Vector3d& at, const Eigen::Vector3d& dir) {
  geometry::Mesh out = m;
  out.triangles.clear();
  auto beyond = [&](int i) {
    const Eigen::Vector3d d = m.vertices[static_cast<size_t>(i)].cast<double>() - at;
    return d.dot(dir) > 0 && d.norm() < 0.25;
  };
  for (const auto& t : m.triangles)
    if (!(beyond(t[0]) && beyond(t[1]) && beyond(t[2]))) out.triangles.push_back(t);
  return out;
}

Eigen::Vector3d target(const body::FitResult& fit, const std::string& name) {
  for (const auto& t : fit.targets)
    if (t.name == name) return t.position;
  ADD_FAILURE() << "no target " << name;
  return Eigen::Vector3d::Zero();
}

}  // namespace

TEST(ArmFit, AHandLostFromTheHullIsRestoredToTheOtherArmsLength) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  const synth::Subject s = synth::load_subject(synth::SubjectKind::kMakeHuman, test::shared_data());
  const auto theirs = body::joint_positions(s.model.skeleton, body::forward_kinematics(s.model.skeleton, s.base_pose));
  const int hand_r = synth::find_bone(s.model.skeleton, synth::BoneRole::kHand, -1);
  const int radius_r = synth::find_bone(s.model.skeleton, synth::BoneRole::kRadius, -1);
  ASSERT_GE(hand_r, 0);
  ASSERT_GE(radius_r, 0);
  const Eigen::Vector3d rig_wrist = theirs[static_cast<size_t>(hand_r)];
  const Eigen::Vector3d dir = (rig_wrist - theirs[static_cast<size_t>(radius_r)]).normalized();
  // Cut 2 cm beyond the wrist, across the forearm: the palm and fingers go.
  const geometry::Mesh cut = cut_beyond(body::pose_mesh(s.model, s.base_pose), rig_wrist + 0.02 * dir, dir);
  const body::FitResult fit = body::fit_skeleton(body::default_skeleton(), cut);
  const Eigen::Vector3d ours = target(fit, "wrist_r"), left = target(fit, "wrist_l");
  std::printf("right wrist %.1f cm from the rig's (left %.1f cm from its mirror)\n", 100 * (ours - rig_wrist).norm(),
              100 * (left - Eigen::Vector3d(-rig_wrist.x(), rig_wrist.y(), rig_wrist.z())).norm());
  EXPECT_LT((ours - rig_wrist).norm(), 0.04);
}
