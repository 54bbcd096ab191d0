#include "ui/time_left.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tt::ui {

double TimeLeftEstimator::smoothed_rate(double t, double f) const {
  const double target = f / t;  // the whole job's average rate so far
  const double alpha = 1 - std::exp(-std::max(0.0, t - t_) / o_.smoothing_s);
  return rate_ + alpha * (target - rate_);
}

void TimeLeftEstimator::add(double elapsed_s, double fraction) {
  const double t = std::max(elapsed_s, t_);
  const double f = std::clamp(fraction, f_, 1.0);
  if (f >= o_.min_fraction && t >= o_.min_elapsed_s && t > 0) {
    rate_ = started_ ? smoothed_rate(t, f) : f / t;
    started_ = true;
  }
  t_ = t;
  f_ = f;
}

std::optional<double> TimeLeftEstimator::remaining_s(double elapsed_s) const {
  if (!started_) return std::nullopt;
  const double rate = smoothed_rate(std::max(elapsed_s, t_), f_);  // no progress since: slower
  if (!(rate > 0)) return std::nullopt;
  return std::max(o_.floor_s, (1 - f_) / rate);
}

std::string time_left_text(double seconds) {
  char b[64];
  if (!(seconds >= 10)) return "a few seconds left";
  if (seconds < 57.5) {
    std::snprintf(b, sizeof b, "about %d s left", static_cast<int>(5 * std::lround(seconds / 5)));
    return b;
  }
  const long minutes = std::max(1L, std::lround(seconds / 60));
  if (minutes < 60) {
    std::snprintf(b, sizeof b, "about %ld min left", minutes);
    return b;
  }
  const long tens = std::lround(seconds / 600);  // 10-minute steps
  if (tens % 6 == 0) std::snprintf(b, sizeof b, "about %ld h left", tens / 6);
  else std::snprintf(b, sizeof b, "about %ld h %ld min left", tens / 6, 10 * (tens % 6));
  return b;
}

}  // namespace tt::ui
