#pragma once

// The run's outcome as the virtual world saw it: what svr_virtual_world prints when it exits
// (ToTable) and writes with --summary (ToYaml, read by deploy/run_scenario.sh,
// deploy/run_main.sh and the integration tests).

#include <cstdint>
#include <string>

#include "svr/virtual_world/scenario_session.h"

namespace svr::virtual_world {

/// The node's render and pose counters, for the summary.
struct RenderCounts {
  std::uint64_t lidar_renders = 0;
  std::uint64_t camera_renders = 0;
  std::uint64_t renders_skipped = 0;  ///< real frames that arrived while a render was busy
  std::uint64_t stale_poses = 0;      ///< ticks or renders without a current ego pose
};

struct ScenarioSummary {
  std::string scenario;
  std::string world;
  bool finished = false;
  bool passed = false;
  double scenario_time_s = 0;
  std::int64_t start_stamp_ns = 0;  ///< node time of scenario time 0
  std::int64_t end_stamp_ns = 0;    ///< node time of the last tick stepped
  double distance_m = 0;
  double route_progress_m = 0;
  std::uint32_t collisions = 0;
  std::uint32_t road_exits = 0;
  std::uint32_t missed_turns = 0;
  std::uint32_t junctions_passed = 0;  ///< junctions of the route driven through
  double min_time_to_collision_s = 0;  ///< +inf if nothing ever closed in
  std::string message;
  std::uint64_t lidar_renders = 0;
  std::uint64_t camera_renders = 0;
  std::uint64_t renders_skipped = 0;  ///< real frames that arrived while a render was busy
  std::uint64_t stale_poses = 0;      ///< ticks or renders without a current ego pose

  /// A Markdown table, for the launcher's report.
  std::string ToTable() const;
  /// A YAML map of every field but the two stamps, one `key: value` line each (scripts read
  /// it with awk): numbers with 6 significant digits, min_time_to_collision_s to the
  /// microsecond (.inf if none), message double-quoted.
  /// @throws std::runtime_error if yaml-cpp's emitter fails (its error in the message).
  std::string ToYaml() const;
};

/// The summary of @p session now: the final outcome once finished, else the monitor's
/// verdict so far with finished and passed false and a message saying so; @p counts as given.
ScenarioSummary SummarizeScenario(const ScenarioSession& session, const RenderCounts& counts);

/// @p s as "1.23 s"; "none" if not finite (an infinite time-to-collision).
std::string FormatSeconds(double s);

/// The log lines of a run, one sentence each.
/// "collision of the ego with <other> at t = 10.70 s (min time-to-collision before it 0.42 s)".
std::string DescribeCollision(const CollisionEvent& contact);
/// "scenario <name>: t =   4.0 / 30 s, driven 2.10 m, collisions 0, road exits 0, min TTC 1.53 s".
std::string DescribeProgress(const ScenarioSession& session);
/// "scenario <name> finished: passed" or "... finished: FAILED (<reason>)".
std::string DescribeFinish(const std::string& scenario_name, const scenario::EpisodeOutcome& outcome);

}  // namespace svr::virtual_world
