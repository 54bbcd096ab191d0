// A stage's progress and stop token (core/util/job.hpp) across threads. Also built under
// ThreadSanitizer (test_threads, ./turntable test --tsan).
#include <atomic>
#include <stop_token>
#include <thread>

#include <gtest/gtest.h>

#include "core/util/error.hpp"
#include "core/util/job.hpp"

TEST(JobContext, AStopRequestedOnAnotherThreadIsSeenAndThrowsCancelled) {
  std::stop_source src;
  tt::JobContext ctx;
  ctx.stop = src.get_token();
  std::atomic<int> reports{0};
  ctx.on_progress = [&](const tt::ProgressInfo&) { ++reports; };
  std::thread stopper([&] { src.request_stop(); });
  stopper.join();
  EXPECT_TRUE(ctx.stop_requested());
  EXPECT_THROW(ctx.check_stop(), tt::Cancelled);
  ctx.report(0.5, "x");
  EXPECT_EQ(reports, 1);
}
