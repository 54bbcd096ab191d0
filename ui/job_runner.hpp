#pragma once
// Background jobs for the studio (ARCHITECTURE.md "Threads"): one std::jthread per job running a
// function that takes a tt::JobContext (stop token + progress). The UI reads a copy of the
// status each frame; results travel as immutable snapshots (ui/snapshot.hpp), never as shared
// mutable state. A job's exception becomes its error message; it never ends the studio.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/util/job.hpp"

namespace tt::ui {

enum class JobState { kIdle, kRunning, kDone, kCancelled, kFailed };
const char* job_state_name(JobState s);

struct JobStatus {
  std::string name;
  JobState state = JobState::kIdle;
  double fraction = 0;
  std::string phase, message, error;
  double elapsed_s = 0;
  /// Remaining time extrapolated from the progress so far; nullopt before any progress.
  std::optional<double> remaining_s;
  /// For a stopped job: seconds from cancel() to the worker's return.
  std::optional<double> stop_latency_s;
};

using JobFn = std::function<void(const JobContext&)>;

/// One job at a time (the studio's steps depend on each other's outputs).
class JobRunner {
 public:
  JobRunner();
  ~JobRunner();  // requests stop and joins
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  /// Called from the worker (any thread) on progress, at most every 200 ms, and when the job
  /// ends: the studio wakes its window to draw the change.
  void set_wake(std::function<void()> wake);
  /// Back to "no job has run" (another project was opened); nothing happens while one runs.
  void reset();
  /// Starts `fn` on a worker thread at normal priority; false (and nothing started) while
  /// another job runs.
  bool start(const std::string& name, JobFn fn);
  /// Requests a stop; the worker returns at its next check_stop().
  void cancel();
  bool running() const;
  JobStatus status() const;
  /// Waits up to `timeout` for the worker to finish; true when it has.
  bool wait_for(std::chrono::milliseconds timeout) const;

 private:
  using Clock = std::chrono::steady_clock;
  void finish(JobState s, const std::string& error);
  void finish_locked(JobState s, const std::string& error);
  mutable std::mutex mutex_;
  mutable std::condition_variable done_cv_;
  JobStatus status_;
  Clock::time_point started_, cancel_requested_;
  bool cancel_pending_ = false;
  std::function<void()> wake_;
  Clock::time_point last_wake_;
  std::jthread worker_;
};

}  // namespace tt::ui
