#pragma once

// The virtual sensors' render requests (one per real scan or frame stamp) between the node's
// receive threads and its render thread. A render can take longer than a sensor's period on a
// busy machine: only the newest pending request per sensor is kept, so the renders stay
// current, and every superseded request is counted.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>

namespace svr::virtual_world {

class RenderRequests {
 public:
  enum class Sensor { kLidar, kCamera };

  /// The stamps to render now (either may be absent).
  struct Batch {
    std::optional<std::int64_t> lidar_ns;
    std::optional<std::int64_t> camera_ns;
  };

  /// Asks for a render of @p sensor at @p t_ns; replaces (and counts) a pending one.
  void Request(Sensor sensor, std::int64_t t_ns);
  /// Blocks until a request is pending or Stop() was called; takes the pending requests.
  /// @returns nullopt once stopped (pending requests are then dropped).
  std::optional<Batch> Wait();
  /// Wakes Wait() for good.
  void Stop();
  /// Requests replaced by a newer one before they were taken.
  std::uint64_t superseded() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Batch pending_;
  bool stopped_ = false;
  std::uint64_t superseded_ = 0;
};

/// Tells when a tick timer on a sim clock has not ticked for a while: the sim holds its clock
/// (waiting for the driver's first command), and readers that matched late would get no state.
class HeldClockDetector {
 public:
  /// @param after_ns wall time without a new tick after which the clock counts as held.
  explicit HeldClockDetector(std::int64_t after_ns) : after_ns_(after_ns) {}
  /// Called periodically with the timer's tick count and the wall time (ns, any epoch).
  /// @returns true once per @p after_ns while no tick came.
  bool Held(std::uint64_t ticks, std::int64_t wall_ns);

 private:
  std::int64_t after_ns_;
  std::optional<std::uint64_t> ticks_seen_;
  std::int64_t last_change_ns_ = 0;
};

}  // namespace svr::virtual_world
