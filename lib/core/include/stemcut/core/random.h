// A random stream whose output is the same on every platform and standard
// library: mt19937_64 bits (fully specified by the standard) turned into
// uniforms and normals by code of our own, since std::*_distribution results
// differ between library implementations.
#pragma once

#include <cstdint>
#include <random>

namespace stemcut {

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1), 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal (Marsaglia polar method).
  double Normal();
  // Uniform integer in [0, n), n ≥ 1, without modulo bias.
  uint64_t Below(uint64_t n);

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace stemcut
