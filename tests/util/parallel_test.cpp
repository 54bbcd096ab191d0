// The shared thread pool (core/util/parallel.hpp): every index once, results independent of the
// thread count, and callers on several threads at once (stages run as studio jobs while the UI
// thread may run its own loops).
#include <atomic>
#include <numeric>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/util/parallel.hpp"

namespace {

/// Per-index outputs reduced in index order, as the stages do it.
double ordered_sum(std::size_t n) {
  std::vector<double> out(n);
  tt::parallel_for(0, n, [&](std::size_t i) { out[i] = 1.0 / static_cast<double>(i + 1); });
  return std::accumulate(out.begin(), out.end(), 0.0);
}

}  // namespace

TEST(ParallelFor, CallsEveryIndexOnceAndNothingOutside) {
  std::vector<std::atomic<int>> hits(1000);
  tt::parallel_for(10, 1000, [&](std::size_t i) { ++hits[i]; });
  for (std::size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i].load(), i < 10 ? 0 : 1) << i;
  tt::parallel_for(5, 5, [&](std::size_t) { ADD_FAILURE(); });
  tt::parallel_for(7, 3, [&](std::size_t) { ADD_FAILURE(); });
}

TEST(ParallelFor, ResultsDoNotDependOnTheThreadCount) {
  const double want = ordered_sum(5000);
  for (int n : {1, 2, 8}) {
    double got = 0;
    tt::with_threads(n, [&] { got = ordered_sum(5000); });
    EXPECT_EQ(got, want) << n << " threads";
  }
  {
    const tt::ThreadLimit limit(1);
    EXPECT_EQ(ordered_sum(5000), want);
  }
  EXPECT_GE(tt::worker_count(), 1);
}

TEST(ParallelFor, SeveralCallersAtOnceShareThePool) {
  const double want = ordered_sum(20000);
  std::vector<double> got(4, 0.0);
  std::vector<std::thread> callers;
  for (std::size_t k = 0; k < got.size(); ++k)
    callers.emplace_back([&got, k] {
      for (int r = 0; r < 5; ++r) got[k] = ordered_sum(20000);
    });
  for (auto& t : callers) t.join();
  for (double g : got) EXPECT_EQ(g, want);
}
