#include "svr/vehicle/normal_sampler.h"

#include <cmath>

namespace svr::vehicle {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;  // 2^-53
}  // namespace

double NormalSampler::Uniform() {
  return static_cast<double>(engine_() >> 11) * kTwoToMinus53;
}

double NormalSampler::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // u1 in (0, 1] so that log(u1) is finite; u2 in [0, 1).
  const double u1 = static_cast<double>((engine_() >> 11) + 1) * kTwoToMinus53;
  const double u2 = Uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double phi = kTwoPi * u2;
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return r * std::cos(phi);
}

}  // namespace svr::vehicle
