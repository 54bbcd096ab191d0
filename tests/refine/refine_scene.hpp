#pragma once
// The refine tests' scene: the analytic turntable body (tests/hull) as a capture with its exact
// silhouettes, its visual hull, and a one-bone skinned model (every vertex weighted to the root).
#include <vector>

#include <Eigen/Core>

#include "core/body/skinning.hpp"
#include "core/hull/visual_hull.hpp"
#include "tests/hull/hull_scene.hpp"

namespace tt::test {

struct RefineScene {
  TurntableScene scene = make_turntable_scene(12);
  capture::Capture cap;
  silhouette::SilhouetteSet sils;
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> poses;  // one per frame, zero
};

/// The scene's capture and silhouettes (model and poses empty).
inline RefineScene make_refine_scene() {
  RefineScene s;
  scene_capture(s.scene, s.cap, s.sils);
  return s;
}

/// The plain visual hull of the scene's silhouettes at 8 mm.
inline geometry::Mesh scene_hull(const RefineScene& s) {
  hull::Options ho;
  ho.voxel_m = 0.008;
  return hull::extract({hull::capture_piece(s.cap, s.sils)}, ho, {});
}

/// One rigid bone (the table frame itself, with the given freedoms), every vertex of `rest`
/// weighted to it; zero poses for every frame.
inline void set_rigid_model(RefineScene& s, const geometry::Mesh& rest, std::vector<body::Dof> root_dofs = {}) {
  body::Bone root;
  root.name = "root";
  root.tip = Eigen::Vector3d(0, 0, 1);
  root.dofs = std::move(root_dofs);
  s.model = {};
  s.model.skeleton.bones = {root};
  s.model.rest = rest;
  s.model.weights.bone.assign(rest.vertices.size(), {0, -1, -1, -1});
  s.model.weights.weight.assign(rest.vertices.size(), {1.f, 0.f, 0.f, 0.f});
  s.poses.assign(s.cap.frames.size(), s.model.skeleton.zero_pose());
}

}  // namespace tt::test
