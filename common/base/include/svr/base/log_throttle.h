#pragma once

// How often a repeated problem (a rejected command, a dropped image) gets a log line. Every
// occurrence is counted elsewhere (node counters); the log shows the first few and then every
// hundredth, so that a sender stuck on bad input at 50 Hz cannot flood it but is still seen
// while it lasts.

#include <cstdint>

namespace svr::base {

/// The first this many occurrences are each logged.
inline constexpr std::uint64_t kOccurrencesLoggedAtFirst = 5;
/// After them, every this-many-th occurrence is logged.
inline constexpr std::uint64_t kOccurrenceLogInterval = 100;

/// Whether the occurrence numbered @p count_so_far (1 for the first) gets a log line.
constexpr bool WorthALogLine(std::uint64_t count_so_far) {
  return count_so_far >= 1 &&
         (count_so_far <= kOccurrencesLoggedAtFirst || count_so_far % kOccurrenceLogInterval == 0);
}

}  // namespace svr::base
