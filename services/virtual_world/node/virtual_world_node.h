#pragma once

// The virtual world service's DDS side: feeds the twin (svr/virtual_world/virtual_world.h)
// the ego's virtual pose, ticks it on the node's clock, renders its sensors at the real
// sensors' stamps, and publishes obstacles, lights, collisions and the scenario state.
//
// Config file (deploy/config/virtual_world.yaml):
//
//   virtual_world: {...}           # VirtualWorldConfig (svr/virtual_world/virtual_world_config.h)
//   node:
//     ego_pose: passthrough        # passthrough (ground truth through a calibration) | colocation
//     passthrough_calibration: ground_truth   # ground_truth (the sim's true offset) | config
//     render_lidar: true           # render at each real scan's stamp
//     render_camera: true          # render at each real frame's stamp
//     publish_static_map: true     # sample and publish the twin's static surfaces at start
//     exit_when_finished: false    # Run() returns once the scenario is over
//     progress_period_s: 2         # scenario time between progress lines in the log
//     min_progress_m: 1.0          # route progress a run needs to pass (besides no collision,
//                                  # no road exit, no missed turn)

#include <atomic>
#include <memory>
#include <string>

#include "svr/base/config.h"
#include "svr/dds/node.h"
#include "svr/virtual_world/virtual_world_config.h"

namespace svr::virtual_world {

enum class EgoPoseSource { kPassthrough, kColocation };

struct VirtualWorldNodeConfig {
  VirtualWorldConfig world;
  EgoPoseSource ego_pose = EgoPoseSource::kPassthrough;
  bool calibration_from_ground_truth = true;
  bool render_lidar = true;
  bool render_camera = true;
  bool publish_static_map = true;
  bool exit_when_finished = false;
  double progress_period_s = 2;
  double min_progress_m = 1.0;

  /// @throws svr::ConfigError naming file, key and line.
  static VirtualWorldNodeConfig FromConfig(const ConfigNode& root);
  static VirtualWorldNodeConfig LoadFile(const std::string& path);
};

/// The run's outcome as the virtual world saw it.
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
  /// YAML, for scripts.
  std::string ToYaml() const;
};

class VirtualWorldNode {
 public:
  /// Loads the scenario and twin, creates every endpoint, publishes the static data.
  /// @throws svr::ConfigError, std::invalid_argument, DdsError.
  VirtualWorldNode(dds::Node& node, const VirtualWorldNodeConfig& config);
  ~VirtualWorldNode();
  VirtualWorldNode(const VirtualWorldNode&) = delete;
  VirtualWorldNode& operator=(const VirtualWorldNode&) = delete;

  /// Ticks and renders until @p stop, or, with exit_when_finished, until the scenario ends.
  void Run(const std::atomic<bool>& stop);

  ScenarioSummary Summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::virtual_world
