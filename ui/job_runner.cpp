#include "ui/job_runner.hpp"

#include <condition_variable>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <tbb/task_scheduler_observer.h>

namespace tt::ui {

namespace {

// Jobs run below the UI's priority (nice 10): on a machine of two cores the stage's thread and
// the shared pool's workers yield to the UI thread, which keeps drawing while a stage computes.
void lower_this_thread() { setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10); }

class LowPriorityWorkers final : public tbb::task_scheduler_observer {
 public:
  LowPriorityWorkers() { observe(true); }
  void on_scheduler_entry(bool is_worker) override {
    if (is_worker) lower_this_thread();
  }
};

}  // namespace

JobRunner::JobRunner() {
  static LowPriorityWorkers workers;
  (void)workers;
}

void JobRunner::reset() {
  if (running()) return;
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> g(mutex_);
  status_ = JobStatus{};
  cancel_pending_ = false;
}

const char* job_state_name(JobState s) {
  switch (s) {
    case JobState::kIdle: return "idle";
    case JobState::kRunning: return "running";
    case JobState::kDone: return "done";
    case JobState::kCancelled: return "cancelled";
    case JobState::kFailed: return "failed";
  }
  return "?";
}

JobRunner::~JobRunner() {
  if (worker_.joinable()) {
    worker_.request_stop();
    worker_.join();
  }
}

bool JobRunner::start(const std::string& name, JobFn fn) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (status_.state == JobState::kRunning) return false;
  lock.unlock();
  if (worker_.joinable()) worker_.join();  // the previous worker has finished its function
  lock.lock();
  status_ = JobStatus{};
  status_.name = name;
  status_.state = JobState::kRunning;
  started_ = Clock::now();
  cancel_pending_ = false;
  lock.unlock();
  worker_ = std::jthread([this, fn = std::move(fn)](std::stop_token st) {
    lower_this_thread();
    JobContext ctx;
    ctx.stop = st;
    ctx.on_progress = [this](const ProgressInfo& p) {
      std::lock_guard<std::mutex> g(mutex_);
      status_.fraction = std::clamp(p.fraction, 0.0, 1.0);
      status_.phase = p.phase;
      status_.message = p.message;
    };
    try {
      fn(ctx);
      finish(st.stop_requested() ? JobState::kCancelled : JobState::kDone, {});
    } catch (const Cancelled&) {
      finish(JobState::kCancelled, {});
    } catch (const std::exception& e) {
      finish(JobState::kFailed, e.what());
    } catch (...) {
      finish(JobState::kFailed, "unknown error");
    }
  });
  return true;
}

void JobRunner::finish(JobState s, const std::string& error) {
  std::lock_guard<std::mutex> g(mutex_);
  const auto now = Clock::now();
  status_.state = s;
  status_.error = error;
  status_.elapsed_s = std::chrono::duration<double>(now - started_).count();
  status_.remaining_s.reset();
  if (s == JobState::kDone) status_.fraction = 1.0;
  if (cancel_pending_) status_.stop_latency_s = std::chrono::duration<double>(now - cancel_requested_).count();
  done_cv_.notify_all();
}

void JobRunner::cancel() {
  std::lock_guard<std::mutex> g(mutex_);
  if (status_.state != JobState::kRunning || cancel_pending_) return;
  cancel_pending_ = true;
  cancel_requested_ = Clock::now();
  worker_.request_stop();
}

bool JobRunner::running() const {
  std::lock_guard<std::mutex> g(mutex_);
  return status_.state == JobState::kRunning;
}

JobStatus JobRunner::status() const {
  std::lock_guard<std::mutex> g(mutex_);
  JobStatus s = status_;
  if (s.state == JobState::kRunning) {
    s.elapsed_s = std::chrono::duration<double>(Clock::now() - started_).count();
    if (s.fraction > 0.01) s.remaining_s = s.elapsed_s * (1.0 - s.fraction) / s.fraction;
  }
  return s;
}

bool JobRunner::wait_for(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return done_cv_.wait_for(lock, timeout, [this] { return status_.state != JobState::kRunning; });
}

}  // namespace tt::ui
