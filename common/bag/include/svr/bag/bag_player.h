#pragma once

// Replays a bag's messages with their recorded timing (no DDS here: the caller publishes).

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "svr/bag/bag_reader.h"

namespace svr::bag {

struct PlayOptions {
  /// What `svr bag play` and the sensor gateway's replay use for own_thread_min_bytes.
  /// Publishing a few hundred bytes takes ~0.04 ms, an image or a cloud (230-634 KB) up to
  /// milliseconds (docs/benchmarks.md, "Recorder", sink call); 64 KiB lies between the two.
  static constexpr std::size_t kLargeMessageBytes = 64 * 1024;
  /// What they use for realtime_priority (where the process may).
  static constexpr int kDefaultRealtimePriority = 10;

  double rate = 1.0;            ///< > 0; 2 = twice as fast
  double start_offset_s = 0;    ///< >= 0; skip this much of the bag's beginning
  bool loop = false;            ///< start over at the end (until stopped)
  std::vector<std::string> topics;  ///< only these (empty = all)
  /// The last this much before each message is waited out by busy-waiting, not sleeping, s in
  /// [0, 0.1]: a sleep wakes up late (0.1 ms typically, milliseconds on a loaded machine), and
  /// so does a thread that yields (sched_yield hands the core to whatever else is runnable).
  /// Costs up to this much of a core per deadline of each thread (own_thread_min_bytes). Longer
  /// is not better on a busy machine: a thread that spun away its share of the CPU is then
  /// preempted while it publishes (docs/benchmarks.md, "Recorder"). 0 = sleep only.
  double spin_s = 0.0005;
  /// A topic whose largest message has at least this many bytes (a cloud, an image) is handed
  /// to the sink by a thread of its own, on its own copy of the schedule from the same clock:
  /// its slow sink calls (publishing 600 KB can take milliseconds) then delay only its own
  /// later messages, not the messages of other topics due meanwhile. The other topics share
  /// one thread (the caller's), in the bag's order. The sink is then called concurrently for
  /// *different* topics, never for one topic (its calls keep the bag's order and never
  /// overlap); messages of different threads due within a wake-up jitter of each other may go
  /// out in either order. 0 = one thread for every topic, in the bag's order. (A thread per
  /// small topic would not help: small publishes are quick, and more threads busy-waiting at
  /// the same instant than there are cores delay each other.)
  std::size_t own_thread_min_bytes = 0;
  /// 1..99: the threads that hand messages over run with this SCHED_FIFO priority during
  /// Play() (the caller's thread gets its policy back afterwards), so that other processes
  /// neither delay their wake-up nor preempt them while they publish. The threads of large
  /// topics (own_thread_min_bytes) run one below it (if it is above 1): the small topics' thread
  /// publishes quickly and often, and when more threads are due than there are cores it goes
  /// first rather than waiting for a cloud's publish to end. Needs CAP_SYS_NICE or an
  /// RLIMIT_RTPRIO of at least this; without, Play() runs as with 0 and says so in
  /// PlayStats::realtime. A busy-waiting real-time thread holds its core: keep spin_s short.
  /// 0 = the normal scheduler.
  int realtime_priority = 0;
  /// The schedule of each pass starts this long after the pass begins (or when its first
  /// message has been read, if later), s in [0, 10]: the read-ahead fills and every thread is
  /// waiting for its first message when the first is due, instead of the first messages going
  /// out late while the threads start up.
  double lead_s = 0.05;

  /// @throws std::invalid_argument naming the field.
  void Validate() const;
};

struct PlayStats {
  std::uint64_t messages = 0;
  std::uint64_t loops = 0;
  /// How late each message was handed over compared with its schedule, ns (>= 0), in the
  /// order the messages have in the bag (also when several threads hand them over).
  std::vector<std::int64_t> lateness_ns;
  /// Whether every thread ran with PlayOptions::realtime_priority (false if 0 or refused).
  bool realtime = false;
  /// Why the priority was refused ("" if it was not asked for or was applied).
  std::string realtime_error;
};

/// Why this process may not run a thread under SCHED_FIFO at @p priority ("" if it may, or if
/// @p priority is 0): tried on a short-lived thread, so a player can say so before it plays.
std::string RealtimePriorityRefusal(int priority);

/// Hands every message of a bag to a sink at (recorded time - first time) / rate after the
/// start, in recorded order (per thread, see PlayOptions::own_thread_min_bytes). Lateness is
/// measured against that schedule, so a slow sink makes the following messages (of its
/// thread) late rather than shifting the whole timeline. The bag is read ahead on a thread of
/// its own, a bounded distance (256 messages, 64 MB).
class BagPlayer {
 public:
  /// With own_thread_min_bytes > 0 this scans the bag for each topic's largest message.
  /// @throws std::runtime_error if the bag cannot be opened; std::invalid_argument for options.
  BagPlayer(std::string path, PlayOptions options);

  /// Plays until the end (or, with loop, until @p stop returns true). @p stop is polled at
  /// least every 10 ms while waiting, and before every message. @p on_time is called with the
  /// scheduled bag time (ns since the epoch, for /clock) of each message just before the sink;
  /// its calls never overlap and their times never decrease (with several threads a time
  /// older than one already passed on is skipped). With own_thread_min_bytes = 0 every
  /// callback runs on the calling thread; otherwise @p sink, @p stop and @p on_time may be
  /// called from several threads and must be thread-safe (see PlayOptions::own_thread_min_bytes).
  /// @throws what @p sink throws (after every thread stopped), std::runtime_error if reading
  ///         the bag fails (after the messages read before were played).
  PlayStats Play(const std::function<void(const BagMessage&)>& sink, const std::function<bool()>& stop,
                 const std::function<void(std::int64_t bag_time_ns)>& on_time = {});

  const BagInfo& info() const { return info_; }
  /// The topics handed to the sink by threads of their own (PlayOptions::own_thread_min_bytes).
  std::vector<std::string> own_thread_topics() const;

 private:
  std::string path_;
  PlayOptions options_;
  BagInfo info_;
  std::map<std::string, std::size_t> lane_of_;  ///< topic -> thread (0: the caller's)
  std::size_t lanes_ = 1;
};

}  // namespace svr::bag
