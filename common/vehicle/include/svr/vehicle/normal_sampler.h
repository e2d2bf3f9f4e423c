#pragma once

// Seeded random numbers that are the same on every build of the same code: the sensor models
// must reproduce a run bit for bit from its seed.

#include <cstdint>
#include <random>

namespace svr::vehicle {

/// Standard normal and uniform draws from one seeded std::mt19937_64.
///
/// The engine's output sequence is fixed by the C++ standard; std::normal_distribution's
/// algorithm is not (libstdc++ and libc++ differ), so the normals are made here by the
/// Box-Muller transform. The same seed gives the same sequence on any standard library; bit
/// equality across machines further needs the same libm (std::log, std::cos, std::sin).
class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed) : engine_(seed) {}

  /// A draw from N(0, 1). Box-Muller makes normals in pairs; the second is kept for the next call.
  double Normal();

  /// A draw from U[0, 1) with 53 random bits.
  double Uniform();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace svr::vehicle
