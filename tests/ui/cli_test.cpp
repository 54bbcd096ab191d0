// `turntable studio` as a process: headless through EGL, in a window under Xvfb, and killed in
// the middle of a job without losing the saved edit.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/pipeline/project.hpp"
#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string studio_cmd(const tt::test::TempDir& dir) {
  return "XDG_CONFIG_HOME=" + (dir / "config").string() + " " + TT_TURNTABLE_EXE + " studio";
}

TEST(StudioCli, HeadlessScreenshotAndBadInput) {
  tt::test::TempDir dir;
  const auto demo = tt::test::make_demo(dir.path(), 4, 320, 240);
  const fs::path shot = dir / "shot.png";
  const int rc = std::system((studio_cmd(dir) + " " + demo.project.string() + " --headless --size 800x600 --screenshot " +
                              shot.string() + " > " + (dir / "out.txt").string() + " 2>&1").c_str());
  ASSERT_EQ(WEXITSTATUS(rc), 0) << slurp(dir / "out.txt");
  const cv::Mat img = cv::imread(shot.string());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 600);
  // Bad input: exit status 2 with a one-line error naming the folder.
  const int bad = std::system((studio_cmd(dir) + " " + (dir / "nothing").string() + " --headless --screenshot " +
                               shot.string() + " > " + (dir / "bad.txt").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(bad), 2);
  EXPECT_NE(slurp(dir / "bad.txt").find("nothing"), std::string::npos);
  write(dir / "bad_script.txt", "frame 1\nteleport 3\n");
  const int bad_script = std::system((studio_cmd(dir) + " --headless --script " + (dir / "bad_script.txt").string() +
                                      " > " + (dir / "bad2.txt").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(bad_script), 2);
  EXPECT_NE(slurp(dir / "bad2.txt").find("bad_script.txt:2"), std::string::npos) << slurp(dir / "bad2.txt");
}

/// Starts `turntable studio --headless --script DIR/s.txt` with its output in `out`.
pid_t start_scripted_studio(const tt::test::TempDir& dir, const fs::path& out, const char* size) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
    execl(TT_TURNTABLE_EXE, TT_TURNTABLE_EXE, "studio", "--headless", "--size", size, "--script", (dir / "s.txt").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// Waits until `text` appears in the file (at most 30 s).
bool wait_for_text(const fs::path& out, const std::string& text) {
  for (int i = 0; i < 600; ++i) {
    if (slurp(out).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST(StudioCli, KillingTheProcessMidJobLosesNoSavedEdit) {
  tt::test::TempDir dir;
  const auto demo = tt::test::make_demo(dir.path(), 12, 480, 360, "powell");
  write(dir / "s.txt", "open " + demo.project.string() +
                           "\nmove_mode lengths\nselect_joint radius_l\ndrag_joint_image L 10 -6\n"
                           "print_joint radius_l\nstart_job track\nwait_ms 60000\n");
  const fs::path out = dir / "out.txt";
  const pid_t pid = start_scripted_studio(dir, out, "1024x700");
  ASSERT_GE(pid, 0);
  // Wait until the job runs, let it compute a little, then kill the process without warning.
  const bool started = wait_for_text(out, "job track started");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(started) << slurp(out);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string text = slurp(out);
  EXPECT_EQ(text.find("job track done"), std::string::npos) << "the job should still have been running";
  std::istringstream in(text.substr(text.find("joint radius_l")));
  std::string w, name;
  Eigen::Vector3d printed;
  in >> w >> name >> printed.x() >> printed.y() >> printed.z();
  // The edit saved before the kill is intact and complete (written atomically).
  const auto s = tt::pipeline::load_placed_skeleton(demo.project / "skeleton.json");
  EXPECT_EQ(s.source, "edited");
  const auto J = tt::body::joint_positions(s.skeleton, tt::body::forward_kinematics(s.skeleton, s.pose));
  EXPECT_LT((J[s.skeleton.bone_index("radius_l")] - printed).norm(), 1e-12);
  for (const auto& e : fs::directory_iterator(demo.project))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(StudioCli, SigtermCancelsTheRunningJobAndClosesTheStudio) {
  tt::test::TempDir dir;
  const auto demo = tt::test::make_demo(dir.path(), 12, 480, 360, "powell");
  write(dir / "s.txt", "open " + demo.project.string() + "\nstart_job track\nwait_ms 120000\n");
  const fs::path out = dir / "out.txt";
  const pid_t pid = start_scripted_studio(dir, out, "800x600");
  ASSERT_GE(pid, 0);
  const bool started = wait_for_text(out, "job track started");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  int status = 0;
  bool ended = false;
  for (int i = 0; i < 600 && !ended; ++i) {
    ended = waitpid(pid, &status, WNOHANG) == pid;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!ended) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  ASSERT_TRUE(started) << slurp(out);
  ASSERT_TRUE(ended) << "the studio ignored SIGTERM\n" << slurp(out);
  std::printf("studio stopped %.2f s after SIGTERM\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130) << slurp(out);
  EXPECT_EQ(slurp(out).find("job track done"), std::string::npos) << "the job should have been cancelled\n" << slurp(out);
  for (const auto& e : fs::directory_iterator(demo.project))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

// CPU seconds (user + system) a process has used so far, from /proc/PID/stat.
double cpu_seconds(pid_t pid) {
  const std::string stat = slurp("/proc/" + std::to_string(pid) + "/stat");
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i)
    if (i == 14 || i == 15) ticks += std::stod(field);
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// An idle studio window draws only when something changes: under Xvfb with a project open and
// nothing happening it uses a small fraction of a core (it redrew continuously before).
TEST(StudioCli, IdleWindowUsesLittleCpu) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  tt::test::TempDir dir;
  const auto demo = tt::test::make_demo(dir.path(), 4, 320, 240);
  const fs::path pid_file = dir / "pid", out = dir / "out.txt";
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x800x24' sh -c 'echo $$ > " + pid_file.string() +
                          "; exec env XDG_CONFIG_HOME=" + (dir / "config").string() + " " + TT_TURNTABLE_EXE +
                          " studio --size 1280x800 " + demo.project.string() + "' > " + out.string() + " 2>&1 &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  bool opened = false;
  for (int i = 0; i < 400 && !opened; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    opened = slurp(out).find("studio: opened") != std::string::npos && fs::exists(pid_file);
  }
  ASSERT_TRUE(opened) << slurp(out);
  const pid_t pid = static_cast<pid_t>(std::stol(slurp(pid_file)));
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the views load and settle
  const double c0 = cpu_seconds(pid);
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const double used = cpu_seconds(pid) - c0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // SIGTERM (a logout, a script's kill) closes the window; the idle wait is at most 2 s.
  kill(pid, SIGTERM);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    gone = kill(pid, 0) != 0;
  }
  if (!gone) kill(pid, SIGKILL);
  EXPECT_TRUE(gone) << "the studio window ignored SIGTERM\n" << slurp(out);
  std::printf("idle studio window (Xvfb, 1280x800): %.1f%% of a core over %.1f s\n", 100 * used / wall, wall);
  EXPECT_LT(used / wall, 0.05) << slurp(out);
}

TEST(StudioCli, WindowUnderXvfb) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run not installed";
  tt::test::TempDir dir;
  const auto demo = tt::test::make_demo(dir.path(), 4, 320, 240);
  const fs::path shot = tt::test::output_dir() / "ui_studio_xvfb.png";
  write(dir / "s.txt", "open " + demo.capture.string() +
                           "\nselect_joint tibia_l\ndrag_joint_image R 5 -4\nstart_job check\nwait_job 10000\n"
                           "assert_job_state done\nscreenshot " + shot.string() + "\n");
  const std::string cmd = "xvfb-run -a -s '-screen 0 1280x800x24' env XDG_CONFIG_HOME=" + (dir / "config").string() +
                          " " + TT_TURNTABLE_EXE + " studio --size 1280x800 --script " + (dir / "s.txt").string() + " > " +
                          (dir / "out.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(rc), 0) << slurp(dir / "out.txt");
  EXPECT_NE(slurp(dir / "out.txt").find("GLFW window"), std::string::npos) << slurp(dir / "out.txt");
  const cv::Mat img = cv::imread(shot.string());
  ASSERT_EQ(img.cols, 1280);
  ASSERT_EQ(img.rows, 800);
  EXPECT_EQ(tt::pipeline::load_placed_skeleton(demo.project / "skeleton.json").source, "edited");
}

}  // namespace
