#pragma once

// Private to svr_sim: seeded random streams, reproducible bit for bit. std::mt19937_64 is fully
// specified by the standard, the distributions of <random> are not (libstdc++ and libc++
// differ), so the uniform and normal variates are made here from its raw 64-bit output.

#include <cmath>
#include <cstdint>
#include <random>

namespace svr::sim::detail {

/// SplitMix64 finaliser of (key, index): a well-mixed seed for the index-th stream of a key
/// (Steele, Lea, Flood: "Fast splittable pseudorandom number generators", OOPSLA 2014).
inline std::uint64_t MixSeed(std::uint64_t key, std::uint64_t index) {
  std::uint64_t z = key + 0x9E3779B97F4A7C15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal by Marsaglia's polar method (both variates of a pair are used): a
  /// point uniform in the unit disc, accepted with probability pi / 4. No sin / cos, which
  /// made the Box-Muller transform 7 % of a lidar scan.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0;
    double v = 0;
    double s = 0;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace svr::sim::detail
