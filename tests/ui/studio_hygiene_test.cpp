// Hygiene (issue 24, item 7), headless: opening another project starts every panel afresh, a
// failed open leaves no project folder behind, and closing in the middle of the loop asks, then
// cancels it keeping the steps it had finished.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

TEST(StudioHygiene, AnotherProjectResetsThePanelsAndAFailedOpenLeavesNothing) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto a = tt::test::make_demo(dir / "a");
  const auto b = tt::test::make_demo(dir / "b");
  const auto last_stale = [](const std::string& out) {
    const size_t at = out.rfind("stale");
    return at == std::string::npos ? std::string() : out.substr(at, out.find('\n', at) - at);
  };
  std::string b_alone;  // B's stale steps in a studio that opened only B (one ImGui context at a time)
  {
    auto host = tt::ui::create_headless_host(960, 640);
    tt::ui::Studio studio(*host);
    const auto r = tt::test::run_script(studio, *host, "open " + b.project.string() + "\nprint_stale\n");
    ASSERT_FALSE(r.failed) << r.error;
    b_alone = last_stale(r.out);
  }
  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "open " + a.project.string() + "\n"
                                      "start_job check\n"
                                      "wait_job 20000\n"
                                      "assert_job_state done\n"
                                      "set_setting iterations 1\n"
                                      "print_stale\n"
                                      "open " + b.project.string() + "\n"
                                      "assert_job_state idle\n"
                                      "print_stale\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_NE(r.out.find(" loop"), std::string::npos) << r.out;  // A's change...
  EXPECT_EQ(last_stale(r.out), b_alone) << r.out;               // ...is not B's: B shows its own
  EXPECT_EQ(studio.jobs().status().name, "");

  // A capture folder whose capture.json is broken: the open fails and makes no project.
  const fs::path bad = dir / "bad_capture";
  fs::create_directories(bad);
  std::ofstream(bad / "capture.json") << "{ \"cameras\": [";
  EXPECT_FALSE(studio.open(bad));
  EXPECT_FALSE(fs::exists(dir / "bad_capture.project"));
  EXPECT_EQ(studio.project()->root, fs::absolute(b.project));  // the last good state stays
}

TEST(StudioHygiene, ClosingMidLoopAsksAndKeepsTheFinishedSteps) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path(), 6, 320, 240, "powell");  // tracking runs for minutes
  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "open " + demo.project.string() + "\n"
                                      "start_job loop\n"
                                      "wait_file initial_hull.ply 120000\n"
                                      "close_window\n"
                                      "wait_frames 2\n"
                                      "assert_job_state running\n"
                                      "confirm yes\n"
                                      "wait_closed 10000\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_FALSE(host->open());
  EXPECT_EQ(tt::ui::job_state_name(studio.jobs().status().state), std::string("cancelled"));
  // The finished stages are recorded and their outputs kept; nothing half-written is left.
  std::ifstream f(demo.project / "steps.json");
  ASSERT_TRUE(f.good());
  const auto steps = nlohmann::json::parse(f);
  for (const char* s : {"sfs", "initial_hull"}) EXPECT_TRUE(steps.contains(s)) << steps.dump();
  EXPECT_TRUE(fs::exists(demo.project / "initial_hull.ply"));
  for (const auto& e : fs::recursive_directory_iterator(demo.project))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
