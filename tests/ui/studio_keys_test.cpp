// Keys do one thing and destructive actions ask first (issue 24, item 4), headless through EGL:
// the frame keys never move the keyboard focus, Space plays and pauses without pressing the
// focused button, and reset, cancel and closing with a running job wait for a yes.
#include <sstream>

#include <gtest/gtest.h>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;
using tt::test::run_script;

class StudioKeys : public ::testing::Test {
 protected:
  void SetUp() override { setenv("XDG_CONFIG_HOME", (dir_ / "config").c_str(), 1); }
  tt::test::TempDir dir_;
};

// Keyboard focus on the Jobs panel's "check" button, as after Tab: arrows change the frame,
// Space plays and pauses, and no job starts.
const char* kFocusedButtonScript =
    "wait_frames 2\n"
    "focus_item Jobs check\n"
    "wait_frames 2\n"
    "assert_focus Jobs check\n"
    "key right\n"
    "key right\n"
    "key left\n"
    "key end\n";

TEST_F(StudioKeys, FrameKeysAndSpaceNeverReachTheFocusedButton) {
  const auto demo = tt::test::make_demo(dir_.path());
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = run_script(studio, *host,
                            "open " + demo.project.string() + "\n" + kFocusedButtonScript +
                                "assert_frame 5\n"
                                "assert_focus Jobs check\n"
                                "key space\n"
                                "wait_frames 3\n"
                                "assert_playing true\n"
                                "assert_job_state idle\n"
                                "key space\n"
                                "assert_playing false\n"
                                "assert_job_state idle\n"
                                "assert_focus Jobs check\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
}

// The same keys given to ImGui (no reserved keys, as before): its navigation moves the focus
// off the button and Space presses whatever has it. This shows the test above can fail.
TEST_F(StudioKeys, WithoutReservedKeysImGuiNavigationTakesThem) {
  const auto demo = tt::test::make_demo(dir_.path());
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  host->set_reserved_keys({});
  const auto moved = run_script(studio, *host,
                                "open " + demo.project.string() + "\n" + kFocusedButtonScript + "assert_focus Jobs check\n");
  ASSERT_TRUE(moved.failed) << moved.out;
  EXPECT_NE(moved.error.find("keyboard focus is not on"), std::string::npos) << moved.error;
  const auto pressed = run_script(studio, *host,
                                  "focus_item Jobs check\n"
                                  "wait_frames 2\n"
                                  "key space\n"
                                  "wait_frames 2\n"
                                  "wait_job 10000\n"
                                  "assert_job_state done\n");
  ASSERT_FALSE(pressed.failed) << pressed.error << "\n" << pressed.out;
  EXPECT_EQ(studio.jobs().status().name, "check");
}

TEST_F(StudioKeys, ResetAndCancelAskFirst) {
  const auto demo = tt::test::make_demo(dir_.path(), 12, 480, 360, "powell");
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = run_script(studio, *host,
                            "open " + demo.project.string() + "\n"
                            "move_mode lengths\n"
                            "select_joint radius_l\n"
                            "print_joint radius_l\n"
                            "drag_joint_image L 12 -8\n"
                            "print_joint radius_l\n"
                            "reset_skeleton\n"
                            "wait_frames 2\n"
                            "print_joint radius_l\n"
                            "confirm no\n"
                            "print_joint radius_l\n"
                            "reset_skeleton\n"
                            "confirm yes\n"
                            "print_joint radius_l\n"
                            "start_job track\n"
                            "ask_cancel_job\n"
                            "wait_ms 300\n"
                            "assert_job_state running\n"
                            "confirm no\n"
                            "wait_ms 200\n"
                            "assert_job_state running\n"
                            "ask_cancel_job\n"
                            "confirm yes\n"
                            "assert_job_stopped_within_ms 5000\n"  // the latency itself is StudioJobs' to check
                            "assert_job_state cancelled\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  std::istringstream lines(r.out);
  std::vector<Eigen::Vector3d> j;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream ls(line);
    std::string w, name;
    Eigen::Vector3d p;
    if (ls >> w >> name >> p.x() >> p.y() >> p.z() && w == "joint") j.push_back(p);
  }
  ASSERT_EQ(j.size(), 5u) << r.out;
  EXPECT_GT((j[1] - j[0]).norm(), 0.01);  // dragged
  EXPECT_EQ(j[2], j[1]);                  // asked, not reset yet
  EXPECT_EQ(j[3], j[1]);                  // declined
  EXPECT_EQ(j[4], j[0]);                  // confirmed: back to the opened skeleton
}

TEST_F(StudioKeys, ClosingWithARunningJobAsksThenCancelsAndCloses) {
  const auto demo = tt::test::make_demo(dir_.path(), 12, 480, 360, "powell");
  {
    auto host = tt::ui::create_headless_host(960, 640);
    tt::ui::Studio studio(*host);
    const auto r = run_script(studio, *host,
                            "open " + demo.project.string() + "\n"
                            "start_job track\n"
                            "wait_ms 200\n"
                            "close_window\n"
                            "wait_frames 3\n"
                            "assert_job_state running\n"
                            "confirm no\n"
                            "wait_frames 3\n"
                            "assert_job_state running\n"
                            "close_window\n"
                            "confirm yes\n"
                            "wait_closed 5000\n");
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    EXPECT_FALSE(host->open());
    EXPECT_EQ(tt::ui::job_state_name(studio.jobs().status().state), std::string("cancelled"));
  }
  // Without a job, closing needs no answer (one ImGui context at a time: the first is gone).
  auto host2 = tt::ui::create_headless_host(640, 480);
  tt::ui::Studio idle(*host2);
  const auto r2 = run_script(idle, *host2, "open " + demo.project.string() + "\nclose_window\nwait_closed 1000\n");
  ASSERT_FALSE(r2.failed) << r2.error;
  EXPECT_FALSE(host2->open());
}

}  // namespace
