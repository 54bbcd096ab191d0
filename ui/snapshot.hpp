#pragma once
// The newest immutable result of a job (ARCHITECTURE.md "Threads"): the worker publishes a
// std::shared_ptr<const T>, the UI takes it at the start of a frame and draws from its own
// copy without holding any lock.
#include <memory>
#include <mutex>

namespace tt::ui {

template <class T>
class Latest {
 public:
  void publish(std::shared_ptr<const T> v) {
    std::lock_guard<std::mutex> g(mutex_);
    value_ = std::move(v);
    ++version_;
  }
  /// The newest value when it is newer than `seen` (and updates `seen`); nullptr otherwise.
  std::shared_ptr<const T> take_if_newer(unsigned long& seen) const {
    std::lock_guard<std::mutex> g(mutex_);
    if (version_ == seen) return nullptr;
    seen = version_;
    return value_;
  }
  std::shared_ptr<const T> get() const {
    std::lock_guard<std::mutex> g(mutex_);
    return value_;
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const T> value_;
  unsigned long version_ = 0;
};

}  // namespace tt::ui
