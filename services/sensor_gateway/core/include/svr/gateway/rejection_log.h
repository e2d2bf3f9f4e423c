#pragma once

// How often the gateway logs a rejected drive command. Every rejection is counted (node
// counters, ArbiterCounters); the log shows the first few and then every hundredth, so that a
// sender stuck on bad commands at 50 Hz cannot flood it but is still seen while it lasts.

#include <cstdint>

namespace svr::gateway {

/// The first this many rejections are each logged.
inline constexpr std::uint64_t kRejectionsLoggedAtFirst = 5;
/// After them, every this-many-th rejection is logged.
inline constexpr std::uint64_t kRejectionLogInterval = 100;

/// Whether the rejection numbered @p rejected_so_far (1 for the first) is logged.
constexpr bool ShouldLogRejection(std::uint64_t rejected_so_far) {
  return rejected_so_far <= kRejectionsLoggedAtFirst || rejected_so_far % kRejectionLogInterval == 0;
}

}  // namespace svr::gateway
