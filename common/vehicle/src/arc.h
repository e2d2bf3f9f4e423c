#pragma once

// Exact motion along a circular arc, shared by the bicycle model and dead reckoning.

#include <cmath>

namespace svr::vehicle::detail {

/// sin(u) / u, with its Taylor series near 0 where the quotient loses precision. For
/// |u| < 1e-4 the next omitted term, u^6 / 5040, is below 2e-28: far under double rounding.
inline double Sinc(double u) {
  if (std::abs(u) < 1e-4) {
    const double u2 = u * u;
    return 1.0 - u2 / 6.0 + u2 * u2 / 120.0;
  }
  return std::sin(u) / u;
}

/// Moves the planar pose (x, y, yaw) forward by arc length `distance` (signed) while the
/// heading turns by `dyaw`: the chord of that arc has length distance * sinc(dyaw / 2) and
/// points along yaw + dyaw / 2. Exact for any circle, and for a straight line (dyaw = 0).
inline void AdvanceOnArc(double distance, double dyaw, double& x, double& y, double& yaw) {
  const double chord = distance * Sinc(0.5 * dyaw);
  const double heading = yaw + 0.5 * dyaw;
  x += chord * std::cos(heading);
  y += chord * std::sin(heading);
  yaw += dyaw;
}

inline constexpr double kPi = 3.14159265358979323846264338327950288;

/// yaw wrapped to [-pi, pi].
inline double WrapAngle(double yaw) { return std::remainder(yaw, 2.0 * kPi); }

}  // namespace svr::vehicle::detail
