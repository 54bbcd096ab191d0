#pragma once
// The shared thread pool (TBB's). Results must not depend on the number of threads:
// callers write per-index outputs and reduce in index order.
#include <cstddef>
#include <functional>

namespace tt {

/// Calls fn(i) for i in [begin, end) on the shared pool.
void parallel_for(std::size_t begin, std::size_t end, const std::function<void(std::size_t)>& fn);

/// Number of worker threads of the shared pool.
int worker_count();

/// Limits the shared pool to n threads for the life of the returned object (0 = machine default).
class ThreadLimit {
 public:
  explicit ThreadLimit(int n);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  void* impl_;
};

/// Runs fn with the shared pool at exactly n threads (more than the machine's cores too: the
/// determinism tests run 8 threads on 2 cores).
void with_threads(int n, const std::function<void()>& fn);

}  // namespace tt
