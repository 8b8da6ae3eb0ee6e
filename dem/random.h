// Deterministic random numbers for the DEM: a seed gives the same specimen on every machine, compiler and
// thread count, so nothing here uses the standard library's distributions (their algorithms differ
// between implementations).
#pragma once

#include <cmath>
#include <cstdint>

namespace rockcreep::dem {

// splitmix64 with uniform [0,1) and normal draws.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL) {}

  double uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }

  // Standard normal by the Box-Muller transform (one of the pair; the other is discarded so that every
  // draw consumes exactly two uniforms).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
  }

  // Normal with the given mean and standard deviation, truncated to mean +- truncation x sd by redrawing.
  double truncated_normal(double mean, double sd, double truncation) {
    if (sd <= 0.0) return mean;
    for (;;) {
      const double z = normal();
      if (std::fabs(z) <= truncation) return mean + sd * z;
    }
  }

 private:
  std::uint64_t state_;
};

}  // namespace rockcreep::dem
