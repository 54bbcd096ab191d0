// The studio end to end, headless through EGL in this process (issue 9 acceptance): open the
// demo project, drag a joint in an image view, run and cancel a job, save a screenshot; the
// edited skeleton reopens exactly.
#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

using tt::test::run_script;
using tt::test::ScriptRun;

class StudioHeadless : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("XDG_CONFIG_HOME", (dir_ / "config").c_str(), 1);  // keep the recent list out of $HOME
    demo_ = tt::test::make_demo(dir_.path());
  }
  tt::test::TempDir dir_;
  tt::test::DemoPaths demo_;
};

TEST_F(StudioHeadless, DragJobCancelScreenshotAndExactReopen) {
  const fs::path shot = tt::test::output_dir() / "ui_studio_headless.png";
  Eigen::Vector3d before, after;
  std::vector<Eigen::Vector3d> joints_at_close;
  Eigen::VectorXd pose_at_close;
  {
    auto host = tt::ui::create_headless_host(1280, 800);
    tt::ui::Studio studio(*host);
    const ScriptRun r = run_script(studio, *host,
                             "open " + demo_.capture.string() + "\n"  // a capture: its project is next to it
                             "frame 2\n"
                             "move_mode lengths\n"
                             "select_joint radius_l\n"
                             "print_joint radius_l\n"
                             "drag_joint_image L 12 -8\n"
                             "print_joint radius_l\n"
                             "move_mode ik\n"
                             "select_joint tibia_r\n"
                             "drag_joint_image R -6 -4\n"
                             "start_job check\n"
                             "wait_job 5000\n"
                             "assert_job_state done\n"
                             "screenshot " + shot.string() + "\n");
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    EXPECT_EQ(studio.project()->root, fs::absolute(demo_.project));
    std::istringstream lines(r.out);
    std::string w, name;
    lines >> w >> name >> before.x() >> before.y() >> before.z() >> w >> name >> after.x() >> after.y() >> after.z();
    EXPECT_GT((after - before).norm(), 0.01) << r.out;
    // The joint moved in camera L's image plane: its depth in L is unchanged.
    const auto& cap = *studio.capture();
    const tt::capture::Projector pl(cap.cameras[0], cap.camera_from_table(0, 2));
    EXPECT_NEAR(pl.depth(after), pl.depth(before), 1e-9);
    Eigen::Vector2d a, b;
    ASSERT_TRUE(pl.project(before, a));
    ASSERT_TRUE(pl.project(after, b));
    EXPECT_GT((b - a).norm(), 8.0);  // 14 screen pixels at a view scale near 1
    // The IK drag kept every bone's length (the knee moved by the hip's angles).
    const auto& ed = studio.editor();
    const int knee = ed.current().skeleton.bone_index("tibia_r"), hip = ed.current().skeleton.bones[knee].parent;
    EXPECT_NEAR((ed.joints()[knee] - ed.joints()[hip]).norm(), ed.current().skeleton.bones[knee].rest_offset.col(3).head<3>().norm(), 1e-9);
    EXPECT_GT(ed.current().pose.norm(), 0.1);  // IK turned angles (the first drag changed only offsets)
    EXPECT_EQ(ed.saves(), 2);
    joints_at_close = ed.joints();
    pose_at_close = ed.current().pose;
  }
  // Saved at once and atomically; a new studio shows exactly the edited joint.
  const auto saved = tt::pipeline::load_placed_skeleton(demo_.project / "skeleton.json");
  EXPECT_EQ(saved.source, "edited");
  auto host = tt::ui::create_headless_host(640, 480);
  tt::ui::Studio studio(*host);
  ASSERT_TRUE(studio.open(demo_.project));
  EXPECT_EQ(studio.editor().current().pose, pose_at_close);
  EXPECT_EQ(studio.editor().joints(), joints_at_close);  // bit for bit
  const cv::Mat img = cv::imread(shot.string());
  ASSERT_EQ(img.cols, 1280);
  ASSERT_EQ(img.rows, 800);
}

}  // namespace

namespace {

// Tracking runs in the background while the UI keeps drawing at 1280x800 (software GL); the
// figure is printed (speed targets are checked by reading it, not by a timed assertion). The
// job stops within 0.5 s of cancel.
TEST(StudioJobs, TrackWhileDrawingThenCancel) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  // 36 frames: Powell's tracking of 12 took 2.6 s on the development machine, so the job had
  // ended before the script cancelled it (at 2.8 s).
  const auto demo = tt::test::make_demo(dir.path(), 36, 480, 360, "powell");
  const fs::path shot = tt::test::output_dir() / "ui_studio_tracking.png";
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const ScriptRun r = run_script(studio, *host,
                                 "open " + demo.project.string() + "\n"
                                 "start_job track\n"
                                 "wait_ms 300\n"
                                 "reset_frame_times\n"
                                 "play\n"
                                 "wait_ms 2500\n"
                                 "print_frame_times\n"
                                 "assert_job_state running\n"
                                 "screenshot " + shot.string() + "\n"
                                 "cancel_job\n"
                                 "assert_job_stopped_within_ms 500\n"
                                 "assert_job_state cancelled\n");
  std::cout << r.out;
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_NE(r.out.find("p95"), std::string::npos);
}

// Every pipeline step runs alone from the studio on the demo project (each reuses what the
// previous one left in the project folder); a settings change is saved in project.json and
// marks the steps that read it, and those after them, stale until they run again.
TEST(StudioJobs, EveryStepRunsAloneAndASettingMarksItsStepsStale) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path());
  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  std::string script = "open " + demo.project.string() + "\n"
                       "set_setting iterations 1\n"
                       "set_setting voxel_mm 12\n"
                       "set_setting fit_cycles 1\n";
  for (const char* step : {"segment", "sfs", "hull", "fit", "skin", "refine", "final", "texture", "evaluate"})
    script += std::string("start_job ") + step + "\nwait_job 600000\nassert_job_state done\n";
  script += "print_stale\nset_setting outlier_views 1\nprint_stale\nset_setting photo_weight -1\n";
  const ScriptRun r = run_script(studio, *host, script);
  std::cout << r.out;
  // The last line fails: a negative weight is out of its range, and says so.
  ASSERT_TRUE(r.failed) << r.out;
  EXPECT_NE(r.error.find("photo_weight"), std::string::npos) << r.error;
  const std::string out = r.out;
  const size_t first = out.find("stale"), second = out.find("stale", first + 5);
  ASSERT_NE(second, std::string::npos) << out;
  const std::string after = out.substr(second, out.find('\n', second) - second);
  for (const char* s : {"refine", "final", "texture", "evaluate", "loop"}) EXPECT_NE(after.find(s), std::string::npos) << after;
  for (const char* s : {"segment", "sfs", "hull", "skin"}) EXPECT_EQ(after.find(std::string(" ") + s), std::string::npos) << after;
  // Saved where the command line and the next studio session read it.
  const auto reopened = tt::pipeline::open_project(demo.project);
  EXPECT_EQ(reopened.settings.outlier_views, 1);
  EXPECT_EQ(reopened.settings.iterations, 1);
  for (const char* f : {"sfs_hull.ply", "initial_hull.ply", "iter_00/rest.ply", "iter_01/rest.ply", "final/poses.json",
                        "model.glb", "report.json"})
    EXPECT_TRUE(fs::exists(demo.project / f)) << f;
}

}  // namespace
