#pragma once

// The gateway's `replay` source: a bag recorded from a robot played as the robot, as
// `svr bag play` plays it (svr::bag::BagPlayer and BagPublisher), with the bag's time as
// /clock. Which topics are played, and under which names, is RouteReplayTopics'
// (svr/gateway/replay_routes.h).

#include <atomic>
#include <cstdint>
#include <memory>

#include "command_intake.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "svr/bag/bag_player.h"
#include "svr/bag/bag_publisher.h"
#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/gateway/gateway_config.h"
#include "svr/gateway/ros2_topic_map.h"

namespace svr::gateway {

class ReplaySource {
 public:
  /// Opens the bag, routes its topics and creates their writers: the clouds' and images' in a
  /// participant of their own named node.name() + "_replay_large".
  /// @param robot_topics the robot driver names a bag recorded with `ros2 bag record` may use.
  /// @throws std::invalid_argument for a routed topic whose type is not a ROS 2 type name or
  ///   a bag without any robot sensor topic; what BagPlayer and BagPublisher throw.
  ReplaySource(dds::Node& node, const ReplaySourceConfig& config, const Ros2TopicMap& robot_topics);
  ReplaySource(const ReplaySource&) = delete;
  ReplaySource& operator=(const ReplaySource&) = delete;

  /// The bag's first time, ns: the source's clock before it plays.
  Nanoseconds start_ns() const { return player_->info().starting_time_ns; }

  /// Plays the bag until its end (or stop), then waits for @p stop. After each /clock tick
  /// @p now_ns holds the bag's time, and at most every @p status_period_ns the status of
  /// @p intake's output is published.
  void Run(const std::atomic<bool>& stop, Nanoseconds status_period_ns, std::atomic<Nanoseconds>& now_ns,
           CommandIntake& intake);

  /// Messages played so far.
  std::uint64_t relayed() const { return relayed_.load(); }

 private:
  dds::Node& node_;
  std::unique_ptr<bag::BagPlayer> player_;
  // The clouds' and images' writers: a participant sends one message at a time, so in the
  // gateway's own a cloud's publish would hold up the IMU sample due meanwhile.
  std::unique_ptr<bag::BagPublisher> publisher_;
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock_;
  std::atomic<std::uint64_t> relayed_{0};
};

}  // namespace svr::gateway
