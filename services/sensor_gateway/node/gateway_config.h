#pragma once

// The sensor gateway's configuration file (deploy/config/sensor_gateway.yaml):
//
//   source: sim                  # sim | ros2 | replay
//   status_rate_hz: 50           # /svr/drive/status, and the control rate of the ros2 source
//   arbitration: {command_timeout_s: 0.2, max_future_stamp_s: 0.05, mode: auto_expert}
//   sim:                         # SimSourceConfig (svr/gateway/sim_source_config.h), plus
//     wait_for_command_s: 30     # hold the start until a first valid command (0 = do not wait)
//   replay:                      # a bag recorded from a robot (svr_recorder or ros2 bag record)
//     bag: /path/to/bag          # relative to this file
//     rate: 1.0
//     start_offset_s: 0
//     loop: false
//     ground_truth: true         # also the /svr/sim/... topics of a bag recorded in the sim
//     realtime_priority: 10      # SCHED_FIFO for the player's threads where permitted; 0 = off
//   ros2:                        # Ros2TopicMap (svr/gateway/ros2_topic_map.h), plus
//     scan: ""                   # a sensor_msgs/LaserScan topic converted to the lidar cloud
//     command_output: twist      # twist (/cmd_vel) | ackermann (AckermannDriveStamped)

#include <optional>
#include <string>

#include "svr/base/config.h"
#include "svr/gateway/command_arbiter.h"
#include "svr/gateway/ros2_topic_map.h"
#include "svr/gateway/sim_source_config.h"

namespace svr::gateway {

enum class SourceKind { kSim, kRos2, kReplay };

enum class CommandOutput { kTwist, kAckermann };

struct Ros2SourceConfig {
  Ros2TopicMap topics;
  std::string scan;  ///< LaserScan input converted to PointCloud2 on topics.svr_lidar_points; "" = none
  CommandOutput command_output = CommandOutput::kTwist;
};

/// bag::PlayOptions::kDefaultRealtimePriority, as `svr bag play` (static_assert in
/// gateway_node.cpp; this header stays free of the recorder's).
inline constexpr int kDefaultReplayRealtimePriority = 10;

struct ReplaySourceConfig {
  std::string bag;
  double rate = 1.0;
  double start_offset_s = 0;
  bool loop = false;
  bool ground_truth = true;
  /// The player's threads run SCHED_FIFO at this priority where the process may (root,
  /// CAP_SYS_NICE, RLIMIT_RTPRIO; the shipped unit forbids it: RestrictRealtime=yes), else the
  /// normal scheduler and a warning; 0 = the normal scheduler (PlayOptions::realtime_priority).
  int realtime_priority = kDefaultReplayRealtimePriority;
};

struct GatewayConfig {
  SourceKind source = SourceKind::kSim;
  double status_rate_hz = 50;
  CommandArbiterConfig arbitration;
  std::optional<SimSourceConfig> sim;  ///< set when source is sim
  double wait_for_command_s = 30;
  Ros2SourceConfig ros2;  ///< also the robot topic names a replayed bag may use
  ReplaySourceConfig replay;

  /// @throws svr::ConfigError naming file, key and line.
  static GatewayConfig FromConfig(const ConfigNode& root);
  static GatewayConfig LoadFile(const std::string& path);
};

}  // namespace svr::gateway
