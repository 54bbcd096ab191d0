// Partial redraw (ui/damage.hpp): the rectangle a frame redraws, and frames built from partial
// redraws identical to frames drawn whole.
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <imgui.h>
#include <opencv2/core.hpp>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/damage.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

using tt::ui::DamageRect;
using tt::ui::DamageTracker;

// Two fixed windows side by side: "left" (0..300) shows `left`, "right" (400..640) shows `right`.
void two_windows(const std::string& left, const std::string& right) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(300, 200));
  ImGui::Begin("left", nullptr, ImGuiWindowFlags_NoDecoration);
  ImGui::TextUnformatted(left.c_str());
  ImGui::End();
  ImGui::SetNextWindowPos(ImVec2(400, 100));
  ImGui::SetNextWindowSize(ImVec2(240, 150));
  ImGui::Begin("right", nullptr, ImGuiWindowFlags_NoDecoration);
  ImGui::TextUnformatted(right.c_str());
  ImGui::End();
}

TEST(Damage, RedrawsOnlyTheWindowThatChanged) {
  auto host = tt::ui::create_headless_host(640, 400);
  DamageTracker damage;
  const auto frame = [&](const std::string& l, const std::string& r) {
    host->begin_frame();
    two_windows(l, r);
    ImGui::Render();
    return damage.update(*ImGui::GetDrawData());
  };
  // ImGui lays windows out over the first frames; the first update is always the whole display.
  DamageRect d = frame("a", "b");
  EXPECT_EQ(d.x0, 0);
  EXPECT_EQ(d.y0, 0);
  EXPECT_EQ(d.x1, 640);
  EXPECT_EQ(d.y1, 400);
  for (int i = 0; i < 3; ++i) frame("a", "b");
  EXPECT_TRUE(frame("a", "b").empty()) << "an unchanged frame redraws nothing";
  d = frame("a", "b changed");
  ASSERT_FALSE(d.empty());
  // The right window's rectangle and a few pixels of antialiased border around it.
  EXPECT_GE(d.x0, 396);
  EXPECT_GE(d.y0, 96);
  EXPECT_LE(d.x1, 640);
  EXPECT_LE(d.y1, 254);
  EXPECT_LT(damage.last_share(), 0.15);
  EXPECT_TRUE(frame("a", "b changed").empty());
  // A texture whose pixels changed under the same id: the whole display.
  tt::ui::mark_textures_changed();
  d = frame("a", "b changed");
  EXPECT_EQ(d.x1 - d.x0, 640);
  EXPECT_EQ(d.y1 - d.y0, 400);
  damage.invalidate();
  EXPECT_EQ(frame("a", "b changed").x1, 640);
}

// A texture whose pixels changed under the same id: where it is drawn, nothing else.
TEST(Damage, ATextureChangeRedrawsWhereItIsDrawn) {
  auto host = tt::ui::create_headless_host(640, 400);
  DamageTracker damage;
  const unsigned tex = 4242;  // never bound: update() only reads the draw lists
  const auto frame = [&] {
    host->begin_frame();
    two_windows("a", "b");
    ImGui::SetNextWindowPos(ImVec2(100, 250));
    ImGui::SetNextWindowSize(ImVec2(200, 120));
    ImGui::Begin("image", nullptr, ImGuiWindowFlags_NoDecoration);
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(tex)), ImVec2(64, 48));
    ImGui::End();
    ImGui::Render();
    return damage.update(*ImGui::GetDrawData());
  };
  for (int i = 0; i < 4; ++i) frame();
  ASSERT_TRUE(frame().empty());
  tt::ui::mark_texture_changed(tex + 1);  // a texture this frame does not draw
  EXPECT_TRUE(frame().empty());
  tt::ui::mark_texture_changed(tex);
  const DamageRect d = frame();
  ASSERT_FALSE(d.empty());
  // The image's 64 x 48 pixels inside the window's padding, and a pixel of rounding around them.
  EXPECT_GE(d.x0, 100);
  EXPECT_GE(d.y0, 250);
  EXPECT_LE(d.x1 - d.x0, 64 + 4);
  EXPECT_LE(d.y1 - d.y0, 48 + 4);
  EXPECT_TRUE(frame().empty());
}

// Clipping a command to the damage keeps exactly the pixels of its own scissor inside the damage,
// with the backend's truncation of fractional clip rectangles (GL rows counted from the bottom).
TEST(Damage, ClipKeepsTheBackendsPixelsInsideTheRectangle) {
  auto host = tt::ui::create_headless_host(200, 100);
  host->begin_frame();
  ImGui::Render();
  ImDrawList list(ImGui::GetDrawListSharedData());
  list._ResetForNewFrame();
  list.PushClipRect(ImVec2(10.5f, 20.25f), ImVec2(120.75f, 70.5f));
  list.AddRectFilled(ImVec2(0, 0), ImVec2(200, 100), IM_COL32_WHITE);
  ImDrawList* lists[1] = {&list};
  ImDrawData d;
  d.Valid = true;
  d.CmdLists = lists;
  d.CmdListsCount = 1;
  d.DisplaySize = ImVec2(200, 100);
  d.FramebufferScale = ImVec2(1, 1);
  // The whole command's scissor: x from 10 for 110 px; GL rows from trunc(100 - 70.5) = 29 for
  // trunc(50.25) = 50, i.e. image rows 21..70.
  DamageTracker::clip(d, DamageRect{0, 0, 60, 40});
  const ImVec4 c = list.CmdBuffer[0].ClipRect;
  EXPECT_EQ(c.x, 10);
  EXPECT_EQ(c.y, 21);
  EXPECT_EQ(c.z, 60);
  EXPECT_EQ(c.w, 40);
  DamageTracker::clip(d, DamageRect{150, 0, 200, 100});
  EXPECT_LE(list.CmdBuffer[0].ClipRect.z, list.CmdBuffer[0].ClipRect.x) << "outside the damage: skipped";
}

// The studio's frame after a sequence of partial redraws (interaction, and a job whose progress
// redraws the Jobs panel alone) equals the same frame drawn whole.
TEST(Damage, StudioFramesEqualFullRedraws) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir.path() / "config").c_str(), 1);
  const tt::test::DemoPaths demo = tt::test::make_demo(dir.path());
  const std::string script = "open " + demo.project.string() +
                             "\nframe 2\nwait_frames 3\nselect_joint elbow_l\nshading weights\nwait_frames 3\n"
                             "key right\nwait_frames 2\nselect_joint wrist_r\nshading shaded\nframe 1\nwait_frames 3\n"
                             "start_job check\nwait_job 60000\nwait_frames 2\n";
  unsetenv("TT_STUDIO_FULL_REDRAW");
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const tt::test::ScriptRun r = tt::test::run_script(studio, *host, script);
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  cv::Mat partial, whole;
  studio.frame(&partial);
  setenv("TT_STUDIO_FULL_REDRAW", "1", 1);
  studio.frame(&whole);
  unsetenv("TT_STUDIO_FULL_REDRAW");
  ASSERT_EQ(partial.size(), whole.size());
  cv::Mat diff;
  cv::absdiff(partial, whole, diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "pixels that differ from a whole redraw";
}

}  // namespace
