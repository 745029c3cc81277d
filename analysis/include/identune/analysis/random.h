// Portable pseudo-random numbers for simulated excitation and noise that must be
// bit-identical on every platform and standard library: std::uniform_real_distribution and
// std::normal_distribution are implementation-defined, so identune draws its own from
// SplitMix64.
//
//   Random random(seed);
//   double n = sd * random.Normal();
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace identune::analysis {

class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}

  /// SplitMix64 (Steele, Lea and Flood 2014).
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  /// Standard normal by the Box-Muller transform (one value per call, the cosine branch).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace identune::analysis
