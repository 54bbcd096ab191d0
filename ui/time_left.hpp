#pragma once
// A steady time-left estimate for a job (issue 24, item 6): elapsed x (1 - f) / f on the whole
// job's fraction f, with the rate f / elapsed exponentially smoothed so that a jump of the
// fraction (a stage reused, a stage reporting late) or a stall moves the estimate gradually.
// Pure: fed (elapsed seconds, fraction) samples, no clock of its own.
#include <optional>
#include <string>

namespace tt::ui {

class TimeLeftEstimator {
 public:
  struct Options {
    double min_fraction = 0.05;  // no estimate before this much is done ...
    double min_elapsed_s = 3;    // ... and before this much time has passed
    double smoothing_s = 6;      // time constant of the rate's exponential smoothing
    double floor_s = 1;          // never less while running ("0.0 s left" is never true)
  };
  TimeLeftEstimator() = default;
  explicit TimeLeftEstimator(Options o) : o_(o) {}

  /// A sample: seconds since the job started and the fraction done (0..1). A fraction below the
  /// largest so far is taken as the largest (the estimate assumes no work is undone).
  void add(double elapsed_s, double fraction);
  /// Seconds left at `elapsed_s` (at or after the last sample; no progress since counts as a
  /// slower rate); nullopt while too little is known.
  std::optional<double> remaining_s(double elapsed_s) const;

 private:
  // The smoothed rate after a sample (t, f), from the state before it.
  double smoothed_rate(double t, double f) const;
  Options o_;
  bool started_ = false;  // rate_ holds an estimate
  double t_ = 0, f_ = 0, rate_ = 0;
};

/// What the jobs panel says: "about 40 s left" (5 s steps), "about 2 min left", "about 1 h 20 min
/// left" (10 min steps), "a few seconds left" under 10 s.
std::string time_left_text(double seconds);

}  // namespace tt::ui
