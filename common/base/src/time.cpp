#include "svr/base/time.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svr {

namespace {

// 2^63 is exactly representable as a double; Nanoseconds holds [-2^63, 2^63).
constexpr double kTwoToThe63 = 9223372036854775808.0;

template <class Clock>
Nanoseconds NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

}  // namespace

Nanoseconds SteadyNowNs() { return NowNs<std::chrono::steady_clock>(); }

Nanoseconds SystemNowNs() { return NowNs<std::chrono::system_clock>(); }

double NsToSeconds(Nanoseconds ns) {
  return static_cast<double>(ns) / static_cast<double>(kNanosecondsPerSecond);
}

Nanoseconds SecondsToNs(double seconds) {
  if (!std::isfinite(seconds)) {
    throw std::invalid_argument("SecondsToNs: seconds must be finite, got " +
                                std::to_string(seconds));
  }
  const double ns = std::round(seconds * static_cast<double>(kNanosecondsPerSecond));
  if (ns >= kTwoToThe63 || ns < -kTwoToThe63) {
    throw std::out_of_range("SecondsToNs: " + std::to_string(seconds) +
                            " s does not fit in int64 nanoseconds (about +-292 years)");
  }
  return static_cast<Nanoseconds>(ns);
}

}  // namespace svr
