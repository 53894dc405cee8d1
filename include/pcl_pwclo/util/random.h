// A seeded random source whose sequence is the same on every platform and standard library.
//
// std::mt19937_64 is fully specified by the standard, but the std:: distributions are not, so
// the bounded integers, uniforms and Gaussians are derived here from its raw output.
#pragma once

#include <cstdint>
#include <random>

namespace pcl_pwclo {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Raw 64 random bits.
  std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0, without modulo bias (rejection sampling).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller, one value per call, deterministic).
  double normal();
  /// Normal with the given mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  /// A new independent stream derived from this one (for per-frame or per-thread generators).
  Rng split() { return Rng(engine_() ^ 0x9E3779B97F4A7C15ULL); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace pcl_pwclo
