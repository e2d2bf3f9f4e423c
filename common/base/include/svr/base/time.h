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

/// How far a stamp from outside may lie ahead of the receiver's clock: clocks of one system
/// agree far better (NTP, or the one /clock), and a sim clock runs a control period behind
/// the data at most.
inline constexpr Nanoseconds kMaxStampAheadNs = 2 * kNanosecondsPerSecond;

/// The one clock-sanity policy for stamps from outside: whether @p stamp_ns lies more than
/// kMaxStampAheadNs ahead of the receiver's clock @p now_ns. Such a sample (2^31-1 s, a
/// sender's clock gone wrong) is rejected and counted, never adopted as the newest time: one
/// would make every later sample look out of order. Before the receiver's clock runs (sim
/// time with no /clock yet: @p now_ns <= 0) nothing is judged.
constexpr bool StampFromTheFuture(Nanoseconds stamp_ns, Nanoseconds now_ns) {
  return now_ns > 0 && stamp_ns > now_ns && stamp_ns - now_ns > kMaxStampAheadNs;
}

}  // namespace svr
