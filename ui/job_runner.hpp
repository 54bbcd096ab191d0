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
#include "ui/time_left.hpp"

namespace tt::ui {

enum class JobState { kIdle, kRunning, kDone, kCancelled, kFailed };
const char* job_state_name(JobState s);

struct JobStatus {
  std::string name;
  JobState state = JobState::kIdle;
  double fraction = 0;        // of the whole job (ProgressMap), never decreasing
  double phase_fraction = 0;  // the last report's own fraction (of its phase)
  std::string phase, message, error;
  double elapsed_s = 0;
  /// Time left (TimeLeftEstimator on `fraction`); nullopt before 5% and 3 s, and when not running.
  std::optional<double> remaining_s;
  /// For a stopped job: seconds from cancel() to the worker's return.
  std::optional<double> stop_latency_s;
};

using JobFn = std::function<void(const JobContext&)>;
/// Turns a job's reports into the whole job's fraction; called again with the last report as time
/// passes (a stage that reports rarely). Without one, the largest fraction reported so far.
using ProgressMap = std::function<double(const ProgressInfo& p, double elapsed_s)>;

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
  bool start(const std::string& name, JobFn fn, ProgressMap overall = {});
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
  void take_progress(const ProgressInfo& p);  // under mutex_
  // The whole job's fraction and time left at `elapsed_s` (under mutex_; status() refreshes them).
  void refresh(double elapsed_s) const;
  mutable std::mutex mutex_;
  mutable std::condition_variable done_cv_;
  mutable JobStatus status_;  // status() refreshes the fraction and the time left
  Clock::time_point started_, cancel_requested_;
  bool cancel_pending_ = false;
  ProgressMap overall_;
  mutable TimeLeftEstimator time_left_;
  ProgressInfo last_report_;
  bool reported_ = false;
  std::function<void()> wake_;
  Clock::time_point last_wake_;
  std::jthread worker_;
};

}  // namespace tt::ui
