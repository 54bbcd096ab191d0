// Nothing lost (issue "Reliability", items 6 and 7): `turntable reconstruct` killed without
// warning 20 times at different moments (tracking, refinement, texture, export) and started again
// each time (a start that finishes before its moment starts the project over) leaves a project that reopens, keeps every finished stage, and ends with the same
// model as an uninterrupted run. Unwritable outputs are one clear line.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kFlags[] = {"--iterations", "1", "--voxel-mm", "12", "--fit-cycles", "1", "--texture-size", "256", "--quiet"};

/// Starts `turntable reconstruct CAP --out PROJ` with kFlags; its output goes to `log`.
pid_t start_reconstruct(const fs::path& cap, const fs::path& proj, const fs::path& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  dup2(fd, 1);
  dup2(fd, 2);
  std::vector<const char*> argv = {TT_TURNTABLE_EXE, "reconstruct", cap.c_str(), "--out", proj.c_str()};
  for (const char* f : kFlags) argv.push_back(f);
  argv.push_back(nullptr);
  execv(TT_TURNTABLE_EXE, const_cast<char* const*>(argv.data()));
  _exit(127);
}

TEST(KillResumeCli, KilledTwentyTimesTheProjectResumesToTheSameModel) {
  tt::test::TempDir dir;
  const fs::path cap = dir / "cap", ref = dir / "ref", proj = dir / "killed", log = dir / "log.txt";
  const auto made = tt::test::run_cli("synth --out " + cap.string() + " --frames 6 --step 60 --size 240x180 --quiet");
  ASSERT_EQ(made.status, 0) << made.out;
  std::string flags;
  for (const char* f : kFlags) flags += std::string(" ") + f;
  const auto t0 = std::chrono::steady_clock::now();
  const auto whole = tt::test::run_cli("reconstruct " + cap.string() + " --out " + ref.string() + flags);
  ASSERT_EQ(whole.status, 0) << whole.out;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int kills = 0, finished_early = 0;
  bool last_killed = false;
  for (int start = 0; kills < 20 && start < 40; ++start) {
    const pid_t pid = start_reconstruct(cap, proj, log);
    ASSERT_GT(pid, 0);
    // Moments spread over a whole run; each start resumes where the last one was killed.
    const double wait = seconds * (0.05 + 0.11 * (kills % 7));
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      ++finished_early;  // this start had little left to do: start over, the kill is still owed
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << tt::read_file(log);
      fs::remove_all(proj);
      last_killed = false;
      continue;
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    ++kills;
    last_killed = true;
    // The project reopens: its step log, when there is one, is whole JSON.
    if (fs::exists(proj / "steps.json")) {
      EXPECT_NO_THROW(tt::read_json(proj / "steps.json")) << "after kill " << kills;
    }
  }
  EXPECT_EQ(kills, 20) << finished_early << " starts finished before their moment";
  // The last start runs to the end: the finished stages are reused, the model is the same as
  // the uninterrupted run's, byte for byte, and no temporary file is left behind.
  const auto last = tt::test::run_cli("reconstruct " + cap.string() + " --out " + proj.string() + flags + " --json");
  ASSERT_EQ(last.status, 0) << last.out;
  const nlohmann::json rep = nlohmann::json::parse(last.out.substr(last.out.find('{')));
  if (last_killed) {
    EXPECT_FALSE(rep["reused_steps"].empty()) << rep["ran_steps"].dump();
  }
  std::cout << "one run " << seconds << " s; " << kills << " kills, " << finished_early << " starts finished before their kill\n";
  EXPECT_EQ(tt::read_file(proj / "model.ply"), tt::read_file(ref / "model.ply"));
  EXPECT_EQ(tt::read_file(proj / "model.glb").size(), tt::read_file(ref / "model.glb").size());
  for (const auto& e : fs::recursive_directory_iterator(proj))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(KillResumeCli, AnOutputThatCannotBeWrittenIsOneLine) {
  tt::test::TempDir dir;
  std::ofstream(dir / "a_file") << "x";
  const fs::path under_file = dir / "a_file" / "capture";
  const auto r = tt::test::run_cli("synth --out " + under_file.string() + " --frames 2 --size 80x60 --quiet");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("error: " + under_file.string()), std::string::npos) << r.out;
}

}  // namespace

namespace {

// A project whose saved step files were damaged since (a PLY cut short, a JSON file of another
// shape): the next run computes those stages again, says so, and ends with a model about as good
// (held-out within 0.01; not byte for byte the same model).
TEST(KillResumeCli, AStageWhoseSavedOutputIsDamagedIsComputedAgain) {
  tt::test::TempDir dir;
  const fs::path cap = dir / "cap", proj = dir / "proj";
  ASSERT_EQ(tt::test::run_cli("synth --out " + cap.string() + " --frames 6 --step 60 --size 240x180 --quiet").status, 0);
  std::string flags = " --no-texture";
  for (const char* f : kFlags) flags += std::string(" ") + f;
  const auto first = tt::test::run_cli("reconstruct " + cap.string() + " --out " + proj.string() + flags);
  ASSERT_EQ(first.status, 0) << first.out;
  const double heldout = tt::read_json(proj / "report.json").at("heldout_jaccard").at("refined").get<double>();
  const fs::path rest = proj / "final" / "rest.ply";
  fs::resize_file(rest, fs::file_size(rest) / 2);
  tt::write_json_atomic(proj / "iter_01" / "energy.json", nlohmann::json{{"unexpected", 1}});
  const auto again = tt::test::run_cli("reconstruct " + cap.string() + " --out " + proj.string() + flags);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("warning: stage final: its saved output cannot be read (" + rest.string() + ": truncated"),
            std::string::npos) << again.out;
  EXPECT_NE(again.out.find("warning: stage track_1: its saved output cannot be read"), std::string::npos) << again.out;
  const auto report = tt::read_json(proj / "report.json");
  const auto ran = report.at("ran_steps").get<std::vector<std::string>>();
  EXPECT_NE(std::find(ran.begin(), ran.end(), "final"), ran.end());
  const auto reused = report.at("reused_steps").get<std::vector<std::string>>();
  EXPECT_EQ(std::find(reused.begin(), reused.end(), "final"), reused.end());
  EXPECT_NE(std::find(reused.begin(), reused.end(), "refine_1"), reused.end());
  EXPECT_NEAR(report.at("heldout_jaccard").at("refined").get<double>(), heldout, 0.01);  // 0.927 -> 0.931 here
}

}  // namespace
