// Hand placement in the studio (issue 24, item 2), headless with mouse events on the drawn
// handles: a wrist drag in a camera view moves only that arm, an ankle drag in the 3D view only
// that leg; Mirror after edits is exact (joint positions mirrored within 1 mm about the body's
// sagittal plane); snap-to-silhouette ends a drag on the silhouette's medial axis.
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "core/body/default_skeleton.hpp"
#include "core/body/mirror.hpp"
#include "core/capture/camera.hpp"
#include "core/silhouette/medial_axis.hpp"
#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;
using Joints = std::map<std::string, Eigen::Vector3d>;

// The "joint NAME x y z" lines of a script's output.
Joints parse_joints(const std::string& out) {
  Joints j;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string w, name;
    Eigen::Vector3d p;
    if (ls >> w >> name >> p.x() >> p.y() >> p.z() && w == "joint") j[name] = p;
  }
  return j;
}

class StudioPlacement : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("XDG_CONFIG_HOME", (dir_ / "config").c_str(), 1);
    demo_ = tt::test::make_demo(dir_.path());
    host_ = tt::ui::create_headless_host(1280, 800);
    studio_ = std::make_unique<tt::ui::Studio>(*host_);
    run("open " + demo_.project.string() + "\n");
  }
  std::string run(const std::string& script) {
    const auto r = tt::test::run_script(*studio_, *host_, script);
    EXPECT_FALSE(r.failed) << r.error << "\n" << r.out;
    return r.out;
  }
  Joints joints() { return parse_joints(run("print_joints\n")); }
  // Every joint but `moving` is exactly where it was.
  static void expect_only(const Joints& before, const Joints& after, const std::set<std::string>& moving) {
    ASSERT_EQ(before.size(), after.size());
    for (const auto& [name, p] : before) {
      if (moving.count(name)) continue;
      EXPECT_EQ(after.at(name), p) << name << " moved";
    }
  }
  tt::test::TempDir dir_;
  tt::test::DemoPaths demo_;
  std::unique_ptr<tt::ui::Host> host_;
  std::unique_ptr<tt::ui::Studio> studio_;
};

TEST_F(StudioPlacement, WristDragMovesOnlyThatArmInACameraViewAndTheAnkleOnlyThatLegIn3d) {
  const Joints j0 = joints();
  for (const char* n : {"wrist_l", "wrist_r", "ankle_l", "ankle_r", "head_top", "elbow_l", "knee_r", "pelvis"})
    EXPECT_EQ(j0.count(n), 1u) << n;
  EXPECT_EQ(j0.count("radius_l"), 0u);  // joints are named as joints, not bones
  run("move_mode ik\nselect_joint wrist_l\ndrag_joint_image L 8 -12\n");
  const Joints j1 = joints();
  EXPECT_GT((j1.at("wrist_l") - j0.at("wrist_l")).norm(), 0.02);
  EXPECT_GT((j1.at("elbow_l") - j0.at("elbow_l")).norm(), 0.001);
  expect_only(j0, j1, {"wrist_l", "elbow_l", "shoulder_l"});
  EXPECT_LT((j1.at("shoulder_l") - j0.at("shoulder_l")).norm(), 0.05);  // the clavicle helps a little at most
  // The arm kept its lengths.
  const auto& sk = studio_->editor().current().skeleton;
  const auto base = tt::body::default_skeleton();
  for (int b = 0; b < sk.bone_count(); ++b) {
    EXPECT_EQ(sk.bones[b].rest_offset, base.bones[b].rest_offset) << sk.bones[b].name;
    EXPECT_EQ(sk.bones[b].tip, base.bones[b].tip) << sk.bones[b].name;
  }
  // In the 3D view: the ankle turns hip and knee of its leg only.
  run("select_joint ankle_r\ndrag_joint_3d 10 -12\n");
  const Joints j2 = joints();
  EXPECT_GT((j2.at("ankle_r") - j1.at("ankle_r")).norm(), 0.01);
  expect_only(j1, j2, {"knee_r", "ankle_r", "toe_r"});
  // The pelvis carries the whole body.
  run("select_joint pelvis\ndrag_joint_image R 6 4\n");
  const Joints j3 = joints();
  const Eigen::Vector3d shift = j3.at("pelvis") - j2.at("pelvis");
  EXPECT_GT(shift.norm(), 0.005);
  for (const auto& [name, p] : j2) EXPECT_LT((j3.at(name) - p - shift).norm(), 1e-9) << name;
}

TEST_F(StudioPlacement, MirrorAfterEditsIsExactAboutTheBodysSagittalPlane) {
  // Edits first: the right wrist by IK, the left knee with lengths changing.
  run("move_mode ik\nselect_joint wrist_r\ndrag_joint_image R -16 -20\n"
      "move_mode lengths\nselect_joint knee_l\ndrag_joint_image L 5 -3\n");
  const auto& ed = studio_->editor();
  const auto check = [&](bool left_to_right) {
    const auto j0 = ed.joints(), t0 = ed.tips();
    const std::string said = run(std::string("mirror ") + (left_to_right ? "left_to_right" : "right_to_left") + "\n");
    EXPECT_NE(said.find(left_to_right ? "mirrored left onto right exactly" : "mirrored right onto left exactly"), std::string::npos) << said;
    const auto j1 = ed.joints(), t1 = ed.tips();
    const auto& sk = ed.current().skeleton;
    const auto plane = tt::body::sagittal_plane(sk, ed.current().pose);
    std::vector<bool> dest(sk.bones.size(), false);
    for (auto [a, b] : tt::body::side_pairs(sk, left_to_right)) {
      dest[static_cast<size_t>(b)] = true;
      EXPECT_LT((j1[b] - plane.reflect(j0[a])).norm(), 1e-3) << sk.bones[b].name;  // within 1 mm
      EXPECT_LT((t1[b] - plane.reflect(t0[a])).norm(), 1e-3) << sk.bones[b].name;
    }
    for (size_t b = 0; b < dest.size(); ++b) {
      if (dest[b]) continue;
      EXPECT_EQ(j1[b], j0[b]) << sk.bones[b].name;  // the other side and the middle stay
      EXPECT_EQ(t1[b], t0[b]) << sk.bones[b].name;
    }
    // Nothing crosses the midline: every bone of each side ends on its side; the feet stay level.
    for (auto [l, r] : tt::body::side_pairs(sk, true)) {
      EXPECT_GT((t1[l] - plane.point).dot(plane.normal), 0.1) << sk.bones[l].name;
      EXPECT_LT((t1[r] - plane.point).dot(plane.normal), -0.1) << sk.bones[r].name;
    }
    EXPECT_NEAR(t1[sk.bone_index("foot_l")].z(), t1[sk.bone_index("foot_r")].z(), 1e-9);
    return said;
  };
  const std::string said = check(false);
  EXPECT_NE(said.find("clavicle_l now starts"), std::string::npos) << said;  // the spine is 7 mm off the plane
  run("undo\n");
  check(true);
}

TEST_F(StudioPlacement, SnapToSilhouetteEndsTheDragOnTheMedialAxis) {
  const auto& cap = *studio_->capture();
  const tt::capture::Projector L(cap.cameras[0], cap.camera_from_table(0, 0));
  const cv::Mat axis = tt::silhouette::medial_axis(cap.load_mask(0, 0));
  const auto off_axis = [&](const std::string& joint) {
    const auto j = parse_joints(run("print_joint " + joint + "\n")).at(joint);
    Eigen::Vector2d uv;
    EXPECT_TRUE(L.project(j, uv));
    const auto near = tt::silhouette::nearest_axis_point(axis, uv, 100);
    EXPECT_TRUE(near.has_value());
    return near ? (*near - uv).norm() : 1e9;
  };
  // Without snapping, an elbow dropped across the arm lands off its middle line.
  run("move_mode lengths\nselect_joint elbow_l\ndrag_joint_image L 0 7\n");
  const double free_px = off_axis("elbow_l");
  EXPECT_GT(free_px, 2.0);
  run("undo\nsnap on\nselect_joint elbow_l\ndrag_joint_image L 0 7\n");
  EXPECT_LT(off_axis("elbow_l"), 0.01);  // lengths mode: exactly on an axis pixel
  const auto& msgs = studio_->messages();
  ASSERT_FALSE(msgs.empty());
  EXPECT_NE(msgs.back().find("snapped to the medial axis"), std::string::npos) << msgs.back();
  // With IK the arm turns towards the axis point as far as its lengths allow.
  run("undo\nmove_mode ik\nselect_joint wrist_l\ndrag_joint_image L 0 8\n");
  EXPECT_LT(off_axis("wrist_l"), 1.5);
}

}  // namespace
