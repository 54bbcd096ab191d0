#include "ui/job_runner.hpp"

#include <condition_variable>

namespace tt::ui {

namespace {
// Progress wakes the UI at most this often (it draws only when something changed).
constexpr auto kWakeInterval = std::chrono::milliseconds(200);
}  // namespace

JobRunner::JobRunner() = default;

void JobRunner::set_wake(std::function<void()> wake) {
  std::lock_guard<std::mutex> g(mutex_);
  wake_ = std::move(wake);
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

bool JobRunner::start(const std::string& name, JobFn fn, ProgressMap overall) {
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
  overall_ = std::move(overall);
  time_left_ = TimeLeftEstimator{};
  last_report_ = ProgressInfo{};
  reported_ = false;
  lock.unlock();
  worker_ = std::jthread([this, fn = std::move(fn)](std::stop_token st) {
    JobContext ctx;
    ctx.stop = st;
    ctx.on_progress = [this](const ProgressInfo& p) {
      std::function<void()> wake;
      {
        std::lock_guard<std::mutex> g(mutex_);
        take_progress(p);
        const auto now = Clock::now();
        if (now - last_wake_ >= kWakeInterval) {
          last_wake_ = now;
          wake = wake_;
        }
      }
      if (wake) wake();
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

void JobRunner::take_progress(const ProgressInfo& p) {
  last_report_ = p;
  reported_ = true;
  status_.phase_fraction = std::clamp(p.fraction, 0.0, 1.0);
  status_.phase = p.phase;
  status_.message = p.message;
  refresh(std::chrono::duration<double>(Clock::now() - started_).count());
}

void JobRunner::refresh(double elapsed_s) const {
  if (reported_) {
    const double f = overall_ ? overall_(last_report_, elapsed_s) : status_.phase_fraction;
    status_.fraction = std::max(status_.fraction, std::clamp(f, 0.0, 1.0));
  }
  time_left_.add(elapsed_s, status_.fraction);
  status_.elapsed_s = elapsed_s;
  status_.remaining_s = time_left_.remaining_s(elapsed_s);
}

void JobRunner::finish(JobState s, const std::string& error) {
  std::function<void()> wake;
  {
    std::lock_guard<std::mutex> g(mutex_);
    finish_locked(s, error);
    wake = wake_;
  }
  if (wake) wake();
}

void JobRunner::finish_locked(JobState s, const std::string& error) {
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
  if (status_.state == JobState::kRunning) refresh(std::chrono::duration<double>(Clock::now() - started_).count());
  return status_;
}

bool JobRunner::wait_for(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return done_cv_.wait_for(lock, timeout, [this] { return status_.state != JobState::kRunning; });
}

}  // namespace tt::ui
