#pragma once
// Small helpers the benchmarks share: a figure formatted for a log line or a table, and the
// median of repeated runs (the figures benchmarks quote).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace tt::app {

/// One number through a printf format ("%.1f s").
inline std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// The median of the values that are numbers (NaN, a run that gave no figure, is left out);
/// NaN when none is.
inline double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace tt::app
