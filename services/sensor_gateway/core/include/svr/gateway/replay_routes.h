#pragma once

// The gateway's `replay` source plays a bag recorded from a robot as if the robot were there.
// Only the robot's sensors come out of a replay (and the sim's ground truth, for evaluation):
// the bag's commands, poses and virtual topics were another run's outputs. This header is the
// DDS-free part: which bag topics are played, under which name, and the player's options.

#include <cstdint>
#include <string>
#include <vector>

#include "svr/bag/bag_player.h"
#include "svr/bag/bag_reader.h"
#include "svr/gateway/gateway_config.h"
#include "svr/gateway/ros2_topic_map.h"

namespace svr::gateway {

/// Bag topics under this prefix are the robot's sensors as SVR names them; replayed as they are.
inline constexpr const char* kRealTopicPrefix = "/svr/real/";
/// Bag topics under this prefix are the simulator's ground truth; replayed as they are when
/// ReplaySourceConfig::ground_truth.
inline constexpr const char* kSimTopicPrefix = "/svr/sim/";

/// One bag topic that is replayed, and where to.
struct ReplayRoute {
  std::string bag_topic;  ///< the name in the bag
  std::string svr_topic;  ///< the name it is published under
  std::string type;       ///< ROS 2 type name as recorded, e.g. "sensor_msgs/msg/Imu"
  std::uint64_t message_count = 0;
};

/// Which of a bag's topics a replay plays.
struct ReplayRouting {
  std::vector<ReplayRoute> routes;   ///< in the bag's topic order
  std::vector<std::string> skipped;  ///< bag topics not replayed, in the bag's topic order
};

/// The routing rules, applied to each topic of @p bag in order:
///  1. a robot driver topic of @p robot_topics (Ros2TopicMap::SensorRoutes' `from`) is
///     replayed under its SVR name (`to`);
///  2. else a topic under kRealTopicPrefix is replayed under its own name, and so is one under
///     kSimTopicPrefix if @p ground_truth;
///  3. every other topic is skipped.
/// Types are not checked here (the node checks that each can be published).
ReplayRouting RouteReplayTopics(const bag::BagInfo& bag, const Ros2TopicMap& robot_topics, bool ground_truth);

/// The player's options for @p config, playing only the routed topics, as `svr bag play` plays:
/// large messages (at least PlayOptions::kLargeMessageBytes: clouds, images) from threads of
/// their own so that their publish does not delay the IMU, at config.realtime_priority.
bag::PlayOptions ReplayPlayOptions(const ReplaySourceConfig& config, const ReplayRouting& routing);

}  // namespace svr::gateway
