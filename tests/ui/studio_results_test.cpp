// The studio's results people read (issue 24, item 6), headless: the plots' axes and the value
// under the mouse, the 3D view's colour bar, and an idle studio that waits instead of drawing.
#include <sstream>

#include <gtest/gtest.h>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

class StudioResults : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("XDG_CONFIG_HOME", (dir_ / "config").c_str(), 1);
    demo_ = tt::test::make_demo(dir_.path());
    // A report with the three series the Plots page shows (6 frames, 4 iterations).
    tt::write_json_atomic(demo_.project / "report.json", nlohmann::json::parse(R"({
      "energy": {"per_iteration": [{"total": 1.345}, {"total": 0.71}, {"total": 0.52}, {"total": 0.4133}],
                 "sil_per_frame": [0.0041, 0.0052, 0.0039, 0.0082, 0.0060, 0.0047]},
      "heldout_jaccard": {"per_frame": {"refined": [0.95, 0.94, 0.96, 0.88, 0.93, 0.95]}}})"));
  }
  tt::test::TempDir dir_;
  tt::test::DemoPaths demo_;
};

TEST_F(StudioResults, PlotsHaveLabelledAxesAndShowTheValueUnderTheMouse) {
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "open " + demo_.project.string() + "\n"
                                      "plot E_sil\n"
                                      "wait_frames 2\n"
                                      "hover_plot 3\n"
                                      "print_plot\n"
                                      "plot energy\n"
                                      "wait_frames 2\n"
                                      "hover_plot 1\n"
                                      "print_plot\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_NE(r.out.find("plot E_sil: 6 values; y ticks 0.002 0.004 0.006 0.008 0.010; x ticks 0 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("; hovered x 3 value 0.0082\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plot energy: 4 values; y ticks 0.0 0.5 1.0 1.5; x ticks 1 2 3 4; hovered x 1 value 1.345\n"), std::string::npos)
      << r.out;
}

TEST_F(StudioResults, FalseColoursHaveAColourBarWithRangeUnitAndBone) {
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  auto r = tt::test::run_script(studio, *host, "open " + demo_.project.string() + "\nwait_frames 2\n");
  ASSERT_FALSE(r.failed) << r.error;
  EXPECT_EQ(studio.shown_legend(), "");  // plain shading: no bar
  r = tt::test::run_script(studio, *host, "shading weights\nselect_joint elbow_l\nwait_frames 3\n");
  ASSERT_FALSE(r.failed) << r.error;
  const std::string& bar = studio.shown_legend();
  EXPECT_NE(bar.find("skinning weight of bone"), std::string::npos) << bar;
  EXPECT_NE(bar.find("[0.0..1.0]"), std::string::npos) << bar;
  const int b = studio.selected_bone();
  ASSERT_GE(b, 0);
  EXPECT_NE(bar.find(studio.editor().current().skeleton.bones[static_cast<size_t>(b)].name), std::string::npos) << bar;
}

TEST_F(StudioResults, AnIdleStudioWaitsForEventsInsteadOfDrawing) {
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host, "open " + demo_.project.string() + "\nwait_frames 5\nidle 2\n");
  ASSERT_FALSE(r.failed) << r.error;
  std::istringstream in(r.out.substr(r.out.find("idle ")));
  std::string word;
  double seconds = 0, cpu = 0, share = 0;
  int frames = -1;
  in >> word >> seconds >> word >> word >> cpu >> word >> share >> word >> word >> word >> word >> frames;
  EXPECT_GE(seconds, 2.0) << r.out;
  // A studio with nothing to do sleeps 2 s per frame (a window's glfwWaitEventsTimeout); one that
  // spins draws hundreds of frames in 2 s.
  EXPECT_GE(frames, 1) << r.out;
  EXPECT_LE(frames, 8) << r.out;
  EXPECT_GE(cpu, 0.0);
}

}  // namespace
