#pragma once
// A small deterministic random generator (SplitMix64) with its own uniform and normal draws, so
// that the same seed gives the same bytes on every standard library (std::normal_distribution
// is implementation-defined). Streams are derived from (seed, purpose, index) so results do not
// depend on the order in which parallel work draws them.
#include <cmath>
#include <cstdint>

namespace tt::synth {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  /// A generator for one purpose (e.g. camera c, frame t) derived from a base seed.
  static Rng stream(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
    Rng r(seed ^ 0x9e3779b97f4a7c15ULL);
    r.state_ ^= r.next() + a * 0xbf58476d1ce4e5b9ULL;
    r.state_ ^= r.next() + b * 0x94d049bb133111ebULL;
    r.state_ ^= r.next() + c * 0x2545f4914f6cdd1dULL;
    r.next();
    return r;
  }

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  int below(int n) { return static_cast<int>(uniform() * n); }
  /// Standard normal (Box-Muller, one value per call).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace tt::synth
