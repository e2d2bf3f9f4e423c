#pragma once

// Replays a bag's messages with their recorded timing (no DDS here: the caller publishes).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "svr/recorder/bag_reader.h"

namespace svr::recorder {

struct PlayOptions {
  double rate = 1.0;            ///< > 0; 2 = twice as fast
  double start_offset_s = 0;    ///< >= 0; skip this much of the bag's beginning
  bool loop = false;            ///< start over at the end (until stopped)
  std::vector<std::string> topics;  ///< only these (empty = all)
  /// The last this much before each message is waited out by yielding, not sleeping, s in
  /// [0, 0.1]: a sleep wakes up to milliseconds late on a loaded machine. Costs up to this much
  /// CPU per message; 0 = sleep only.
  double spin_s = 0.002;

  /// @throws std::invalid_argument naming the field.
  void Validate() const;
};

struct PlayStats {
  std::uint64_t messages = 0;
  std::uint64_t loops = 0;
  /// How late each message was handed over compared with its schedule, ns (>= 0).
  std::vector<std::int64_t> lateness_ns;
};

/// Hands every message of a bag to a sink at (recorded time - first time) / rate after the
/// start, in recorded order. Lateness is measured against that schedule, so a slow sink makes
/// the following messages late rather than shifting the whole timeline.
class BagPlayer {
 public:
  /// @throws std::runtime_error if the bag cannot be opened; std::invalid_argument for options.
  BagPlayer(std::string path, PlayOptions options);

  /// Plays until the end (or, with loop, until @p stop returns true). @p stop is polled at
  /// least every 10 ms while waiting. @p on_time is called with each message's scheduled
  /// bag time (ns since the epoch, for /clock) just before the sink.
  PlayStats Play(const std::function<void(const BagMessage&)>& sink, const std::function<bool()>& stop,
                 const std::function<void(std::int64_t bag_time_ns)>& on_time = {});

  const BagInfo& info() const { return info_; }

 private:
  std::string path_;
  PlayOptions options_;
  BagInfo info_;
};

}  // namespace svr::recorder
