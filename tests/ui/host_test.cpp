// The headless host: ImGui's OpenGL3 backend on an EGL context, synthetic input, frame capture.
#include <gtest/gtest.h>
#include <imgui.h>

#include "tests/test_support.hpp"
#include "ui/host.hpp"

namespace {

TEST(HeadlessHost, DrawsImGuiAndReadsSyntheticInput) {
  auto host = tt::ui::create_headless_host(320, 200);
  ASSERT_TRUE(host->headless());
  bool clicked = false;
  cv::Mat frame;
  auto& in = host->input();
  // Frame 1: hover; frame 2: press; frame 3: release (ImGui 1.86 needs one frame per edge).
  for (int f = 0; f < 4; ++f) {
    in.mouse_x = 60;
    in.mouse_y = 50;
    in.mouse_down[0] = (f == 2);
    host->begin_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(320, 200));
    ImGui::Begin("test", nullptr, ImGuiWindowFlags_NoDecoration);
    ImGui::SetCursorPos(ImVec2(20, 30));
    if (ImGui::Button("press me", ImVec2(120, 40))) clicked = true;
    ImGui::End();
    host->end_frame(f == 3 ? &frame : nullptr);
  }
  EXPECT_TRUE(clicked);
  ASSERT_EQ(frame.cols, 320);
  ASSERT_EQ(frame.rows, 200);
  // The button is drawn where it was placed (top-left origin): its colour differs from the
  // window background well inside it, and the bottom-right corner is plain background.
  const cv::Vec3b inside = frame.at<cv::Vec3b>(50, 60);
  const cv::Vec3b outside = frame.at<cv::Vec3b>(190, 310);
  EXPECT_GT(cv::norm(cv::Vec3d(inside) - cv::Vec3d(outside)), 30.0);
  tt::ui::save_png((tt::test::output_dir() / "ui_host_button.png").string(), frame);
}

}  // namespace
