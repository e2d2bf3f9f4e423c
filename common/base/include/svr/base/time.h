#pragma once

// Time stamps as signed 64-bit nanosecond counts, the form SVR messages and logs use.

#include <cstdint>

namespace svr {

/// A duration or a time stamp in nanoseconds. int64 covers about +-292 years.
using Nanoseconds = std::int64_t;

inline constexpr Nanoseconds kNanosecondsPerSecond = 1'000'000'000;

/// std::chrono::steady_clock now: monotonic, for durations and timeouts; its epoch is
/// unspecified (boot on Linux).
Nanoseconds SteadyNowNs();

/// std::chrono::system_clock now: nanoseconds since the Unix epoch, for stamping data;
/// can jump when the wall clock is set.
Nanoseconds SystemNowNs();

/// `ns` in seconds. Exact up to 2^53 ns (about 104 days), then rounded to double.
double NsToSeconds(Nanoseconds ns);

/// `seconds` in nanoseconds, rounded to the nearest (halves away from zero).
/// @throws std::invalid_argument if `seconds` is NaN or infinite.
/// @throws std::out_of_range if the result does not fit in Nanoseconds.
Nanoseconds SecondsToNs(double seconds);

}  // namespace svr
