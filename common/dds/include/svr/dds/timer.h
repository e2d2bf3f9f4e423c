#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

namespace svr::dds {

class Node;

/// Calls a function every `period` of the node's time (sim time from /clock when the node
/// uses it, else the system clock) on a thread of its own, until destroyed.
///
/// Ticks are due at start + k * period. When the callback takes longer than a period, or
/// sim time jumps ahead, the missed ticks are not replayed: the next tick is the next due
/// one and the skipped ones are counted (`skipped()`, and the node counter
/// "<name> ticks_skipped"). When time goes backwards (a bag played in a loop), the schedule
/// restarts from the new time. A callback that throws is logged and counted
/// ("<name> tick_failed") and the timer keeps running.
class PeriodicTimer {
 public:
  /// @param callback receives the tick's due time in ns.
  /// @throws std::invalid_argument if period <= 0 or name is empty.
  PeriodicTimer(Node& node, std::string name, std::chrono::nanoseconds period,
                std::function<void(std::int64_t due_ns)> callback);
  ~PeriodicTimer();
  PeriodicTimer(const PeriodicTimer&) = delete;
  PeriodicTimer& operator=(const PeriodicTimer&) = delete;

  std::uint64_t ticks() const { return ticks_.load(); }
  std::uint64_t skipped() const { return skipped_.load(); }

 private:
  void Run();

  Node& node_;
  std::string name_;
  std::int64_t period_ns_;
  std::function<void(std::int64_t)> callback_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> skipped_{0};
  std::thread thread_;
};

}  // namespace svr::dds
