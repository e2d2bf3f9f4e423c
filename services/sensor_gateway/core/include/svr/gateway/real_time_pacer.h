#pragma once

// Runs simulated time against wall time at a real-time factor (RTF): simulated time t_sim
// is due at wall time
//
//   w(t_sim) = w_anchor + (t_sim - t_anchor) / rtf,
//
// so RTF 1 is real time, 0.5 half speed, 2 twice as fast, and RTF 0 never waits (as fast as
// possible). The loop calls WaitUntil(t_sim) before publishing what happened up to t_sim; the
// pacer sleeps until w(t_sim) if it is early.
//
// Falling behind (the simulation costs more than real time) is reported, not hidden: every
// WaitUntil measures the lag, now - w(t_sim). A lag beyond max_lag counts one overrun and
// re-anchors the mapping at (now, t_sim), dropping the debt instead of bursting to catch up
// (a burst would feed consumers seconds of data at once); the dropped wall time is summed.
// The achieved factor (simulated time / wall time since Start) then shows the true speed.
//
// Not thread-safe.

#include <cstdint>
#include <memory>

#include "svr/base/time.h"

namespace svr::gateway {

/// The wall clock the pacer reads and sleeps on; injectable so that tests need no sleeps.
class PacerClock {
 public:
  virtual ~PacerClock() = default;
  /// Monotonic wall time, ns.
  virtual Nanoseconds Now() = 0;
  /// Blocks until Now() >= wall_ns (returns at once if it already is).
  virtual void SleepUntil(Nanoseconds wall_ns) = 0;
};

/// std::chrono::steady_clock and std::this_thread::sleep_until.
class SteadyPacerClock : public PacerClock {
 public:
  Nanoseconds Now() override;
  void SleepUntil(Nanoseconds wall_ns) override;
};

struct RealTimePacerConfig {
  /// >= 0 and <= 100; 0 = as fast as possible.
  double real_time_factor = 1.0;
  /// Lag beyond which an overrun is counted and the mapping re-anchored, s, in (0, 60]. A lag
  /// below it is caught up without sleeping. 50 ms is a lidar period at 20 Hz.
  double max_lag_s = 0.05;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

struct PacerStats {
  double achieved_factor = 0;  ///< simulated / wall time since Start; 0 before any wall time passed
  Nanoseconds lag_ns = 0;      ///< at the last WaitUntil: now - due wall time (> 0 behind, <= 0 on time)
  Nanoseconds max_lag_ns = 0;  ///< largest lag seen
  std::uint64_t waits = 0;     ///< WaitUntil calls
  std::uint64_t sleeps = 0;    ///< of them, how many slept
  std::uint64_t overruns = 0;  ///< lags beyond max_lag (each re-anchored)
  Nanoseconds dropped_ns = 0;  ///< wall time forgiven by re-anchoring
};

class RealTimePacer {
 public:
  /// `clock` must outlive the pacer.
  /// @throws std::invalid_argument if config.Validate() does.
  RealTimePacer(const RealTimePacerConfig& config, PacerClock& clock);

  /// Anchors simulated time `sim_ns` to the clock's now and resets the statistics.
  void Start(Nanoseconds sim_ns);

  /// Sleeps until simulated time `sim_ns` is due (never with RTF 0), updates and returns the
  /// statistics. Calls Start(sim_ns) first if Start was not called.
  /// @throws std::invalid_argument if sim_ns is before the previous call's.
  const PacerStats& WaitUntil(Nanoseconds sim_ns);

  const PacerStats& stats() const { return stats_; }
  const RealTimePacerConfig& config() const { return config_; }

 private:
  RealTimePacerConfig config_;
  PacerClock& clock_;
  bool started_ = false;
  Nanoseconds start_wall_ns_ = 0;
  Nanoseconds start_sim_ns_ = 0;
  Nanoseconds anchor_wall_ns_ = 0;
  Nanoseconds anchor_sim_ns_ = 0;
  Nanoseconds last_sim_ns_ = 0;
  PacerStats stats_;
};

}  // namespace svr::gateway
