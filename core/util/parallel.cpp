#include "core/util/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace tt {

void parallel_for(std::size_t begin, std::size_t end, const std::function<void(std::size_t)>& fn) {
  if (end <= begin) return;
  if (end - begin == 1) {
    fn(begin);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) fn(i);
                    });
}

int worker_count() { return tbb::this_task_arena::max_concurrency(); }

ThreadLimit::ThreadLimit(int n)
    : impl_(n > 0 ? new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                            static_cast<std::size_t>(n))
                  : nullptr) {}

ThreadLimit::~ThreadLimit() { delete static_cast<tbb::global_control*>(impl_); }

void with_threads(int n, const std::function<void()>& fn) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n));
  tbb::task_arena arena(n);
  arena.execute(fn);
}

}  // namespace tt
