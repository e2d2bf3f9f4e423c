#pragma once

// One scenario run as the virtual world service drives it: the twin (VirtualWorld) and its
// judge (scenario::EpisodeMonitor on the scenario's route), stepped together on the
// service's ticks.
//
// Ticks: the twin is stepped at most once per service instant. The first ego pose starts the
// scenario from the pose callback while the tick timer may fire at the same instant, so a
// tick at or before the last stepped one is skipped, as is every tick once the scenario has
// finished. Ticks while waiting for the ego are stepped but not remembered (the first pose
// may start the scenario at a pose-less tick's time).
//
// Judging: each tick past the wait that has an ego pose feeds the monitor the ego's planar
// state; on the tick the scenario finishes the monitor's verdict becomes the final outcome.
//
// Not thread-safe, as VirtualWorld: the node serialises every call.

#include <cstdint>
#include <optional>

#include "svr/scenario/episode_monitor.h"
#include "svr/vehicle/bicycle.h"
#include "svr/virtual_world/pose_sample.h"
#include "svr/virtual_world/virtual_world.h"
#include "svr/virtual_world/virtual_world_config.h"

namespace svr::virtual_world {

/// The ego's planar state from a pose: x, y and yaw of B in V, speed = the velocity's
/// component along the heading (the twist is in V); t is left 0 for the caller to set.
vehicle::VehicleState PlanarStateOf(const PoseSample& pose);

class ScenarioSession {
 public:
  /// Loads the scenario and twin of @p world_config.
  /// @param min_progress_m route progress a run needs to pass, m, >= 0.
  /// @param progress_period_s scenario time between progress lines, s, > 0.
  /// @throws svr::ConfigError, std::invalid_argument as VirtualWorld's constructor;
  ///   std::invalid_argument naming the value if @p min_progress_m or @p progress_period_s is
  ///   out of range.
  ScenarioSession(const VirtualWorldConfig& world_config, double min_progress_m, double progress_period_s);

  /// Steps the twin at service time @p t_ns with the ego's pose (nullopt: none is current)
  /// and feeds the monitor (see the file comment).
  /// @return what the step changed; nullopt if the tick was skipped (finished, or @p t_ns
  ///   not after the last tick stepped).
  /// @throws std::invalid_argument from VirtualWorld::Step (a non-finite pose).
  std::optional<StepResult> Tick(std::int64_t t_ns, const std::optional<PoseSample>& ego);

  /// The monitor's verdict so far.
  scenario::EpisodeOutcome CurrentOutcome() const;
  /// The verdict fixed on the tick the scenario finished; nullopt before.
  const std::optional<scenario::EpisodeOutcome>& final_outcome() const { return final_outcome_; }
  /// Service time of the last tick stepped past the wait for the ego; nullopt while waiting.
  std::optional<std::int64_t> last_tick_ns() const { return last_tick_ns_; }

  /// Whether a progress line is due: the scenario is running and progress_period_s of
  /// scenario time have passed since the last due one (the first running call is due).
  /// When due, the next one is scheduled a period later.
  bool TakeProgressLine();

  VirtualWorld& world() { return world_; }
  const VirtualWorld& world() const { return world_; }
  const scenario::EpisodeMonitor& monitor() const { return monitor_; }

 private:
  VirtualWorld world_;
  scenario::EpisodeMonitor monitor_;  // holds a reference to world_.twin()
  double min_progress_m_;
  double progress_period_s_;
  std::optional<scenario::EpisodeOutcome> final_outcome_;
  std::optional<std::int64_t> last_tick_ns_;
  double next_progress_line_s_ = 0;
};

}  // namespace svr::virtual_world
