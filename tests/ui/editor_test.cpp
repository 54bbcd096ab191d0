// Skeleton editing, script parsing, report series and view maths: the studio's logic
// without a window.

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/mirror.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"
#include "ui/report_series.hpp"
#include "ui/script.hpp"
#include "ui/skeleton_editor.hpp"
#include "ui/view_math.hpp"

namespace {

using tt::pipeline::PlacedSkeleton;
using tt::ui::SkeletonEditor;

PlacedSkeleton default_placed() {
  PlacedSkeleton s{tt::body::default_skeleton(), {}, "auto"};
  s.pose = s.skeleton.zero_pose();
  return s;
}

TEST(SkeletonEditor, MovingAJointPutsItOnTheTargetAndKeepsTheOthers) {
  SkeletonEditor ed;
  ed.open(default_placed(), {});
  const int b = ed.current().skeleton.bone_index("radius_l");
  const auto before = ed.joints();
  const Eigen::Vector3d target = before[b] + Eigen::Vector3d(0.03, -0.02, 0.05);
  ed.move_joint(ed.find_handle("elbow_l"), target, tt::ui::MoveMode::kOffset);
  const auto after = ed.joints();
  EXPECT_LT((after[b] - target).norm(), 1e-12);
  const int parent = ed.current().skeleton.bones[b].parent;
  EXPECT_LT((after[parent] - before[parent]).norm(), 1e-12);  // the elbow's parent stays
  EXPECT_LT((ed.tips()[parent] - target).norm(), 1e-12);      // and its tip follows the joint
  EXPECT_EQ(ed.current().source, "edited");
  // The root moves by its translation freedoms, carrying everything.
  const Eigen::Vector3d shift(0.1, 0.0, -0.02);
  ed.move_joint(ed.find_handle("pelvis"), after[0] + shift, tt::ui::MoveMode::kOffset);
  const auto moved = ed.joints();
  for (size_t i = 0; i < moved.size(); ++i) EXPECT_LT((moved[i] - after[i] - shift).norm(), 1e-12) << i;
}

TEST(SkeletonEditor, ScaleMirrorUndoRedoReset) {
  SkeletonEditor ed;
  ed.open(default_placed(), {});
  const auto& sk0 = ed.current().skeleton;
  const int hl = sk0.bone_index("humerus_l"), hr = sk0.bone_index("humerus_r"), rl = sk0.bone_index("radius_l"),
            rr = sk0.bone_index("radius_r");
  const auto j0 = ed.joints();
  const double len = (j0[rl] - j0[hl]).norm(), len_r = (j0[rr] - j0[hr]).norm();
  ed.scale_bone(hl, 1.2);
  EXPECT_NEAR((ed.joints()[rl] - ed.joints()[hl]).norm(), 1.2 * len, 1e-9);
  // Mirror left to right: the right elbow becomes the reflection of the left one, so the two
  // upper arms have the same length again.
  EXPECT_TRUE(ed.mirror(true).problems.empty());
  const auto j2 = ed.joints();
  EXPECT_NEAR((j2[rr] - j2[hr]).norm(), (j2[rl] - j2[hl]).norm(), 1e-9);
  EXPECT_TRUE(ed.can_undo());
  ed.undo();
  EXPECT_NEAR((ed.joints()[rr] - ed.joints()[hr]).norm(), len_r, 1e-9);
  ed.redo();
  EXPECT_NEAR((ed.joints()[rr] - ed.joints()[hr]).norm(), 1.2 * len, 1e-9);
  ed.reset();
  for (size_t i = 0; i < j0.size(); ++i) EXPECT_LT((ed.joints()[i] - j0[i]).norm(), 1e-15);
  EXPECT_EQ(ed.current().source, "auto");
  ed.undo();  // reset is undoable
  EXPECT_NEAR((ed.joints()[rr] - ed.joints()[hr]).norm(), 1.2 * len, 1e-9);
}

TEST(SkeletonEditor, EveryCommittedEditIsSavedAndReloadsExactly) {
  tt::test::TempDir dir;
  const auto file = dir / "skeleton.json";
  SkeletonEditor ed;
  ed.open(default_placed(), file);
  EXPECT_FALSE(std::filesystem::exists(file));  // opening saves nothing
  const int b = ed.current().skeleton.bone_index("tibia_r");
  ed.begin_drag(ed.find_handle("knee_r"));
  ed.drag_to(ed.joints()[b] + Eigen::Vector3d(0.0123456789, 0.01, -0.0071), tt::ui::MoveMode::kOffset);
  EXPECT_EQ(ed.saves(), 0);  // a drag in progress is not saved
  ed.end_drag();
  EXPECT_EQ(ed.saves(), 1);
  const auto back = tt::pipeline::load_placed_skeleton(file);
  EXPECT_EQ(back.source, "edited");
  EXPECT_EQ(back.pose, ed.current().pose);
  ASSERT_EQ(back.skeleton.bone_count(), ed.current().skeleton.bone_count());
  for (int i = 0; i < back.skeleton.bone_count(); ++i) {
    EXPECT_EQ(back.skeleton.bones[i].rest_offset, ed.current().skeleton.bones[i].rest_offset) << i;
    EXPECT_EQ(back.skeleton.bones[i].tip, ed.current().skeleton.bones[i].tip) << i;
  }
  ed.undo();
  EXPECT_EQ(ed.saves(), 2);  // what is shown is what is saved
  EXPECT_EQ(tt::pipeline::load_placed_skeleton(file).source, "auto");
}

// IK drags turn only the dragged limb (issue 24, item 2): a wrist moves that arm's elbow and
// wrist (and its shoulder by the clavicle, a little), nothing else; the pelvis moves everything.
TEST(SkeletonEditor, IkDragOfAWristMovesOnlyThatArmAndTheWristEndsThere) {
  SkeletonEditor ed;
  PlacedSkeleton start = default_placed();
  start.pose = tt::body::a_pose(start.skeleton);
  ed.open(start, {});
  const int w = ed.find_handle("wrist_r");
  ASSERT_GE(w, 0);
  const auto before = ed.handle_positions();
  const Eigen::Vector3d target = before[w] + Eigen::Vector3d(-0.04, -0.12, 0.15);
  ed.begin_drag(w);
  ed.drag_to(target, tt::ui::MoveMode::kIk);
  ed.end_drag();
  const auto after = ed.handle_positions();
  EXPECT_LT((after[w] - target).norm(), 0.003);
  const auto& H = ed.handles();
  for (size_t h = 0; h < H.size(); ++h) {
    if (H[h].name == "wrist_r" || H[h].name == "elbow_r" || H[h].name == "shoulder_r") continue;
    EXPECT_EQ(after[h], before[h]) << H[h].name;
  }
  EXPECT_LT((after[ed.find_handle("shoulder_r")] - before[ed.find_handle("shoulder_r")]).norm(), 0.02);
  // Lengths kept: only angles changed.
  const auto& sk = ed.current().skeleton;
  for (int b = 0; b < sk.bone_count(); ++b) {
    EXPECT_EQ(sk.bones[b].rest_offset, start.skeleton.bones[b].rest_offset);
    EXPECT_EQ(sk.bones[b].tip, start.skeleton.bones[b].tip);
  }
  // The pelvis in IK mode moves the whole body by the root's translation.
  const Eigen::Vector3d shift(0.02, -0.01, 0.03);
  const int pelvis = ed.find_handle("pelvis");
  ed.move_joint(pelvis, after[pelvis] + shift, tt::ui::MoveMode::kIk);
  const auto moved = ed.handle_positions();
  for (size_t h = 0; h < H.size(); ++h) EXPECT_LT((moved[h] - after[h] - shift).norm(), 1e-12) << H[h].name;
  // A tip in length mode: the forearm's length changes, nothing else moves.
  const Eigen::Vector3d tip_target = moved[w] + Eigen::Vector3d(0.01, 0, -0.02);
  ed.move_joint(w, tip_target, tt::ui::MoveMode::kOffset);
  const auto tipped = ed.handle_positions();
  EXPECT_LT((tipped[w] - tip_target).norm(), 1e-12);
  for (size_t h = 0; h < H.size(); ++h)
    if (static_cast<int>(h) != w) {
      EXPECT_EQ(tipped[h], moved[h]) << H[h].name;
    }
}

TEST(SkeletonEditor, MirrorAfterAnEditIsExactAboutTheSagittalPlane) {
  SkeletonEditor ed;
  PlacedSkeleton start = default_placed();
  start.pose = tt::body::a_pose(start.skeleton);
  ed.open(start, {});
  // One edit on the right arm (IK) and one on the left leg (lengths), then right onto left.
  const int w = ed.find_handle("wrist_r");
  ed.move_joint(w, ed.handle_positions()[w] + Eigen::Vector3d(0.03, -0.1, 0.12), tt::ui::MoveMode::kIk);
  const int k = ed.find_handle("knee_l");
  ed.move_joint(k, ed.handle_positions()[k] + Eigen::Vector3d(0.02, -0.03, 0.01), tt::ui::MoveMode::kOffset);
  const auto j0 = ed.joints(), t0 = ed.tips();
  const auto plane = tt::body::sagittal_plane(ed.current().skeleton, ed.current().pose);
  const auto out = ed.mirror(false);
  EXPECT_TRUE(out.problems.empty());
  const auto j1 = ed.joints(), t1 = ed.tips();
  const auto& sk = ed.current().skeleton;
  const auto pairs = tt::body::side_pairs(sk, false);
  EXPECT_EQ(pairs.size(), 6u);  // clavicle, humerus, radius, femur, tibia, foot
  std::vector<bool> dest(sk.bones.size(), false);
  for (auto [r, l] : pairs) {
    dest[static_cast<size_t>(l)] = true;
    EXPECT_LT((j1[l] - plane.reflect(j0[r])).norm(), 1e-3) << sk.bones[l].name;  // within 1 mm
    EXPECT_LT((t1[l] - plane.reflect(t0[r])).norm(), 1e-3) << sk.bones[l].name;
    EXPECT_LT((j1[l] - plane.reflect(j0[r])).norm(), 1e-9) << sk.bones[l].name;  // in fact exactly
  }
  for (size_t b = 0; b < dest.size(); ++b) {
    if (dest[b]) continue;
    EXPECT_EQ(j1[b], j0[b]) << sk.bones[b].name;  // the right side and the middle stay
    EXPECT_EQ(t1[b], t0[b]) << sk.bones[b].name;
  }
  // The default skeleton's spine is off the pelvis's plane: the left clavicle now starts apart.
  ASSERT_EQ(out.notes.size(), 1u);
  EXPECT_NE(out.notes[0].find("clavicle_l"), std::string::npos) << out.notes[0];
}

TEST(Script, ParsesCommandsAndRejectsBadLines) {
  const auto cmds = tt::ui::parse_script("# demo\nopen /tmp/x\nframe 3\ndrag_joint_image L 10 -5  # drag\n\nquit\n", "s.txt");
  ASSERT_EQ(cmds.size(), 4u);
  EXPECT_EQ(cmds[2].name, "drag_joint_image");
  EXPECT_EQ(cmds[2].args[2], "-5");
  EXPECT_EQ(cmds[2].line, 4);
  EXPECT_THROW(tt::ui::parse_script("jump 3\n", "s.txt"), tt::InputError);
  EXPECT_THROW(tt::ui::parse_script("frame\n", "s.txt"), tt::InputError);
  EXPECT_THROW(tt::ui::parse_script("wait_ms soon\n", "s.txt"), tt::InputError);
  EXPECT_THROW(tt::ui::parse_script("key f1\n", "s.txt"), tt::InputError);
  EXPECT_DOUBLE_EQ(tt::ui::percentile({5, 1, 4, 2, 3}, 95), 5);
  EXPECT_DOUBLE_EQ(tt::ui::percentile({5, 1, 4, 2, 3}, 50), 3);
}

TEST(ReportSeries, FindsArraysAndFieldsOfObjectArrays) {
  const auto j = nlohmann::json::parse(R"({"iterations":[{"k":0,"energy":3.0},{"k":1,"energy":2.0}],
     "heldout_jaccard":{"per_frame":[0.9,0.92,0.95],"mean":0.923},"name":"demo"})");
  const auto s = tt::ui::find_series(j);
  const auto* e = tt::ui::pick_series(s, {"energy"});
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->path, "iterations.energy");
  EXPECT_EQ(e->values, (std::vector<float>{3.f, 2.f}));
  const auto* jac = tt::ui::pick_series(s, {"jaccard", "frame"});
  ASSERT_NE(jac, nullptr);
  EXPECT_EQ(jac->values.size(), 3u);
  const auto sc = tt::ui::find_scalars(j);
  EXPECT_NE(std::find(sc.begin(), sc.end(), std::pair<std::string, std::string>{"name", "demo"}), sc.end());
}

TEST(ReportSeries, TheSummaryHeadlineHasTheFiguresFirstAndEveryWarning) {
  const auto j = nlohmann::json::parse(R"({"quality": "poor", "heldout_jaccard": {"sfs": 0.8024, "refined": 0.9612},
     "ground_truth": {"distance_mm": {"sfs": {"gt_to_model": {"mean": 26.96}}, "refined": {"gt_to_model": {"mean": 2.62, "p90": 6.64}}}},
     "timing_s": {"total": 96.04}, "model": {"vertices": 19996, "triangles": 40000, "closed": true, "manifold": true},
     "skeleton_source": "auto", "initial_hull": {"mask_noise_px": 1.234, "noise_tolerance_px": 1.0},
     "calibration": {"applied": true, "gap_before_px": 3.45, "gap_after_px": 1.68,
                     "cameras": [{"camera": "L", "rotation_deg": [0.06, -0.08, -0.06]}, {"camera": "R", "rotation_deg": [0.0, 0.2, 0.12]}]},
     "warnings": ["camera L, frames 0-5 (every frame): the silhouette touches the top image border"]})");
  const auto h = tt::ui::summary_headline(j);
  ASSERT_EQ(h.size(), 9u);
  EXPECT_EQ(h[0].label, "quality");
  EXPECT_TRUE(h[0].warn);
  EXPECT_EQ(h[1].value, "SFS 0.802 -> refined 0.961");
  EXPECT_EQ(h[2].value, "SFS 27.0 mm -> refined 2.6 mm (mean, p90 6.6 mm)");
  EXPECT_EQ(h[3].value, "96.0 s");
  EXPECT_EQ(h[4].value, "19996 vertices, 40000 triangles, closed 2-manifold");
  EXPECT_EQ(h[5].value, "auto");
  EXPECT_EQ(h[6].label, "masks' noise");
  EXPECT_EQ(h[6].value, "1.23 px (tolerated 1.00 px)");
  EXPECT_EQ(h[7].label, "calibration");
  EXPECT_EQ(h[7].value, "cameras turned by up to 0.20 deg: the legs' gap 3.45 -> 1.68 px");
  EXPECT_EQ(h[8].label, "warning");
  EXPECT_TRUE(h[8].warn);
  EXPECT_NE(h[8].value.find("camera L"), std::string::npos);
  // A report of a real capture (no ground truth, no warnings) has no such lines.
  const auto plain = tt::ui::summary_headline(nlohmann::json::parse(R"({"heldout_jaccard": {"refined": 0.9}})"));
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].value, "refined 0.900");
}

TEST(ViewMath, MovingInTheImagePlaneLandsOnThePixelAtTheSameDepth) {
  tt::capture::Camera cam;
  cam.width = 800;
  cam.height = 600;
  cam.K << 700, 0.5, 401, 0, 690, 297, 0, 0, 1;
  cam.distortion = {-0.2, 0.05, 0.001, -0.002, 0.0};
  Eigen::Matrix4d cfp = Eigen::Matrix4d::Identity();
  cfp.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
  cfp.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, -0.2, 3.0);
  const Eigen::Vector3d X(0.2, 0.1, 0.4);
  const Eigen::Vector2d target(520.5, 240.25);
  const auto Y = tt::ui::move_in_image_plane(cam, cfp, X, target);
  ASSERT_TRUE(Y.has_value());
  const tt::capture::Projector p(cam, cfp);
  Eigen::Vector2d uv;
  ASSERT_TRUE(p.project(*Y, uv));
  EXPECT_LT((uv - target).norm(), 1e-6);
  EXPECT_NEAR(p.depth(*Y), p.depth(X), 1e-12);
  // The orbit camera looks at its target: the target projects to the image centre.
  tt::ui::OrbitCamera orbit;
  const auto vc = orbit.camera(640, 480);
  Eigen::Vector2d c;
  ASSERT_TRUE(tt::capture::project_camera_point(vc, (vc.world_to_camera * orbit.target.homogeneous()).head<3>(), c));
  EXPECT_LT((c - Eigen::Vector2d(319.5, 239.5)).norm(), 1e-9);
}

}  // namespace
