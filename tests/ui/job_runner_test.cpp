// The studio's job runner and result snapshots (ui/job_runner.hpp, ui/snapshot.hpp): progress,
// cancel, errors, priority, and a worker publishing while the UI reads. Also built alone under
// ThreadSanitizer (test_threads, ./turntable test --tsan).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <tbb/parallel_for.h>

#include <gtest/gtest.h>

#include "core/util/error.hpp"
#include "ui/job_runner.hpp"
#include "ui/snapshot.hpp"

TEST(JobRunner, ReportsProgressCancelsPromptlyAndKeepsErrors) {
  tt::ui::JobRunner jobs;
  ASSERT_TRUE(jobs.start("spin", [](const tt::JobContext& ctx) {
    for (int i = 0;; ++i) {
      ctx.check_stop();
      ctx.report(std::min(0.99, i / 1000.0), "spin", "step " + std::to_string(i));
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }));
  EXPECT_FALSE(jobs.start("second", [](const tt::JobContext&) {}));  // one at a time
  // Some progress (> 1 %), waited for: a loaded or sanitized run is slower.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (jobs.status().fraction <= 0.011 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  auto st = jobs.status();
  EXPECT_EQ(st.state, tt::ui::JobState::kRunning);
  EXPECT_GT(st.fraction, 0.0);
  EXPECT_EQ(st.phase, "spin");
  // Too early for a time left (before 5% and 3 s it would be a guess that swings).
  if (st.fraction < 0.05 || st.elapsed_s < 3) {
    EXPECT_FALSE(st.remaining_s.has_value());
  }
  jobs.cancel();
  ASSERT_TRUE(jobs.wait_for(std::chrono::milliseconds(500)));
  st = jobs.status();
  EXPECT_EQ(st.state, tt::ui::JobState::kCancelled);
  ASSERT_TRUE(st.stop_latency_s.has_value());
  EXPECT_LT(*st.stop_latency_s, 0.1);
  ASSERT_TRUE(jobs.start("bad", [](const tt::JobContext&) { tt::input_error("capture.json: key \"frames\" missing"); }));
  ASSERT_TRUE(jobs.wait_for(std::chrono::milliseconds(500)));
  EXPECT_EQ(jobs.status().state, tt::ui::JobState::kFailed);
  EXPECT_NE(jobs.status().error.find("frames"), std::string::npos);
}

// A job's progress map turns its reports into the whole job's fraction, which never goes back
// even when a phase restarts its own; the phase's own fraction is kept beside it.
TEST(JobRunner, TheBarShowsTheWholeJobThroughItsProgressMap) {
  tt::ui::JobRunner jobs;
  // Two phases of equal share, each reporting 0..1 of itself.
  const tt::ui::ProgressMap halves = [](const tt::ProgressInfo& p, double) {
    return (p.phase == "second" ? 0.5 : 0.0) + 0.5 * p.fraction;
  };
  std::vector<double> seen;
  ASSERT_TRUE(jobs.start("two", [&](const tt::JobContext& ctx) {
    ctx.report(0.8, "first");
    seen.push_back(jobs.status().fraction);
    ctx.report(0.1, "second");
    seen.push_back(jobs.status().fraction);
    ctx.report(0.05, "first");  // a stray late report of the first phase
    seen.push_back(jobs.status().fraction);
    seen.push_back(jobs.status().phase_fraction);
  }, halves));
  ASSERT_TRUE(jobs.wait_for(std::chrono::seconds(10)));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_DOUBLE_EQ(seen[0], 0.4);
  EXPECT_DOUBLE_EQ(seen[1], 0.55);
  EXPECT_DOUBLE_EQ(seen[2], 0.55);  // not back to 0.025
  EXPECT_DOUBLE_EQ(seen[3], 0.05);
  EXPECT_DOUBLE_EQ(jobs.status().fraction, 1.0);
  EXPECT_FALSE(jobs.status().remaining_s.has_value());  // ended
}

// Jobs run at the UI's own priority (the stage's thread and the shared pool's workers), and wake
// the UI on progress, at most every 200 ms, and when they end.
TEST(JobRunner, RunsAtNormalPriorityAndWakesTheUiSparingly) {
  const int ui_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  tt::ui::JobRunner jobs;
  std::atomic<int> wakes{0};
  jobs.set_wake([&wakes] { ++wakes; });
  std::atomic<int> job_nice{-100}, worst_worker_nice{-100};
  ASSERT_TRUE(jobs.start("nice", [&](const tt::JobContext& ctx) {
    job_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
    tbb::parallel_for(0, 64, [&](int) {
      const int n = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
      for (int w = worst_worker_nice; n > w && !worst_worker_nice.compare_exchange_weak(w, n);) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    });
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(500); ++i)
      ctx.report(0.5, "spin", std::to_string(i));  // thousands of reports
  }));
  ASSERT_TRUE(jobs.wait_for(std::chrono::seconds(10)));
  EXPECT_EQ(job_nice, ui_nice);
  EXPECT_EQ(worst_worker_nice, ui_nice);
  EXPECT_GE(wakes, 2);  // progress and the end
  EXPECT_LE(wakes, 5);  // 500 ms of progress: at most 3 wakes, plus the end
}

// Starting, reporting, reading the status and cancelling from two threads, many times over.
TEST(JobRunner, StartsAndCancelsRepeatedlyWhileTheUiReadsItsStatus) {
  tt::ui::JobRunner jobs;
  std::atomic<int> wakes{0};
  jobs.set_wake([&wakes] { ++wakes; });
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(jobs.start("job " + std::to_string(k), [](const tt::JobContext& ctx) {
      for (int i = 0; i < 20000; ++i) {
        ctx.check_stop();
        ctx.report(i / 20000.0, "spin", std::to_string(i));
      }
    }));
    for (int i = 0; i < 3 && jobs.running(); ++i) (void)jobs.status();
    if (k % 2) jobs.cancel();
    ASSERT_TRUE(jobs.wait_for(std::chrono::seconds(30)));
    const auto st = jobs.status();
    EXPECT_TRUE(st.state == tt::ui::JobState::kDone || st.state == tt::ui::JobState::kCancelled) << k;
  }
  jobs.reset();
  EXPECT_EQ(jobs.status().state, tt::ui::JobState::kIdle);
  EXPECT_GE(wakes, 20);  // every end wakes the UI
}

// A job publishes snapshots while the UI takes the newest: every taken one is whole and newer.
TEST(Latest, TheUiTakesWholeSnapshotsAWorkerPublishes) {
  tt::ui::Latest<std::vector<int>> latest;
  tt::ui::JobRunner jobs;
  ASSERT_TRUE(jobs.start("publish", [&latest](const tt::JobContext&) {
    for (int i = 1; i <= 2000; ++i) latest.publish(std::make_shared<const std::vector<int>>(64, i));
  }));
  unsigned long seen = 0;
  int last = 0;
  while (jobs.running() || last < 2000) {
    const auto v = latest.take_if_newer(seen);
    if (!v) continue;
    EXPECT_TRUE(std::all_of(v->begin(), v->end(), [&](int x) { return x == v->front(); }));
    EXPECT_GT(v->front(), last);
    last = v->front();
  }
  EXPECT_EQ(last, 2000);
  EXPECT_EQ(latest.get()->front(), 2000);
}
