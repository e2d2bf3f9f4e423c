#pragma once

// The sensor gateway's configuration file (deploy/config/sensor_gateway.yaml):
//
//   source: sim                  # sim | ros2 | replay
//   status_rate_hz: 50           # /svr/drive/status, and the control rate of the ros2 source
//   arbitration: {command_timeout_s: 0.2, max_future_stamp_s: 0.05, mode: auto_expert}
//   sim:                         # SimSourceConfig (svr/gateway/sim_source_config.h), plus
//     wait_for_command_s: 30     # hold the start until a first valid command (0 = do not wait)
//                                # (another source leaves this section unread, unchecked)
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
#include <vector>

#include "svr/bag/bag_player.h"
#include "svr/base/config.h"
#include "svr/base/time.h"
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

  /// The sensor relays the source runs: topics.SensorRoutes(), without the lidar cloud's when
  /// `scan` feeds topics.svr_lidar_points instead.
  std::vector<TopicRoute> RelayedRoutes() const;

  /// Reads scan, command_output (twist | ackermann) and the Ros2TopicMap keys from the `ros2`
  /// section @p node, defaults for absent keys.
  /// @throws svr::ConfigError naming file, key and line for an unknown output, a scan that is
  ///   not an absolute topic name, or what Ros2TopicMap::FromConfig throws.
  static Ros2SourceConfig FromConfig(const ConfigNode& node);
};

struct ReplaySourceConfig {
  std::string bag;  ///< absolute, or relative to the working directory; "" = none given
  double rate = 1.0;  ///< in [1e-3, 1e3]; 2 = twice as fast
  double start_offset_s = 0;  ///< s of the bag's beginning skipped, in [0, 1e9]
  bool loop = false;
  bool ground_truth = true;  ///< also replay the /svr/sim/... topics (a bag recorded in the sim)
  /// The player's threads run SCHED_FIFO at this priority where the process may (root,
  /// CAP_SYS_NICE, RLIMIT_RTPRIO; the shipped unit forbids it: RestrictRealtime=yes), else the
  /// normal scheduler and a warning; 0 = the normal scheduler (PlayOptions::realtime_priority).
  /// In [0, 99]; the default is `svr bag play`'s.
  int realtime_priority = bag::PlayOptions::kDefaultRealtimePriority;

  /// Reads the keys above from the `replay` section @p node, defaults for absent keys; a
  /// relative `bag` is resolved against the configuration file's folder.
  /// @throws svr::ConfigError naming file, key and line for a value of the wrong type or out
  ///   of range.
  static ReplaySourceConfig FromConfig(const ConfigNode& node);
};

struct GatewayConfig {
  SourceKind source = SourceKind::kSim;
  double status_rate_hz = 50;  ///< in [1, 1000]
  CommandArbiterConfig arbitration;
  std::optional<SimSourceConfig> sim;  ///< set when source is sim
  double wait_for_command_s = 30;  ///< s, in [0, 3600]; 0 = start at once
  Ros2SourceConfig ros2;  ///< also the robot topic names a replayed bag may use
  ReplaySourceConfig replay;

  /// The period of /svr/drive/status under the sim and replay sources: 1 / status_rate_hz,
  /// rounded to the nearest ns.
  Nanoseconds StatusPeriodNs() const;

  /// Reads the file layout above; rejects unknown keys.
  /// @throws svr::ConfigError naming file, key and line: an unknown source, a sim source
  ///   without a sim section, a replay source without replay.bag, and what the sections'
  ///   FromConfig throw.
  static GatewayConfig FromConfig(const ConfigNode& root);
  /// FromConfig(ConfigNode::LoadFile(path)).
  static GatewayConfig LoadFile(const std::string& path);
};

}  // namespace svr::gateway
