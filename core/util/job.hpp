#pragma once
// Progress and cancellation for long stages (ARCHITECTURE.md "Threads").
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <stop_token>
#include <string>

#include "core/util/error.hpp"

namespace tt {

struct ProgressInfo {
  double fraction = 0.0;   // 0..1 of the whole stage
  std::string phase;       // e.g. "track", "refine"
  std::string message;     // short, e.g. "frame 12/30 sweep 2 E=0.0123"
  // The pipeline stage that reports (core/pipeline/method_stages.hpp: "track_2", "final", ...),
  // set by reconstruct() on every report of its stages; "" outside the pipeline.
  std::string stage = {};
};

/// What a stage gets to report progress and to learn that it should stop.
struct JobContext {
  std::stop_token stop;
  std::function<void(const ProgressInfo&)> on_progress;

  bool stop_requested() const { return stop.stop_requested(); }
  /// Throws tt::Cancelled when a stop was requested.
  void check_stop() const {
    if (stop.stop_requested()) throw Cancelled();
  }
  void report(double fraction, const std::string& phase, const std::string& message = {}) const {
    if (on_progress) on_progress(ProgressInfo{fraction, phase, message});
  }
};

}  // namespace tt
