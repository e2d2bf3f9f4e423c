#include "svr/gateway/replay_routes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace svr::gateway {
namespace {

using ::testing::ElementsAre;

bag::BagInfo BagWith(const std::vector<std::pair<std::string, std::string>>& topics) {
  bag::BagInfo info;
  std::uint64_t count = 10;
  for (const auto& [name, type] : topics) {
    bag::TopicInfo topic;
    topic.name = name;
    topic.type = type;
    info.topics.emplace_back(topic, count++);
  }
  return info;
}

std::vector<std::string> BagTopics(const ReplayRouting& routing) {
  std::vector<std::string> names;
  for (const ReplayRoute& route : routing.routes) names.push_back(route.bag_topic);
  return names;
}

TEST(RouteReplayTopics, RenamesTheRobotDriversTopicsToSvrNames) {
  const Ros2TopicMap robot;
  const ReplayRouting routing = RouteReplayTopics(
      BagWith({{"/imu", "sensor_msgs/msg/Imu"}, {"/points", "sensor_msgs/msg/PointCloud2"}, {"/odom", "nav_msgs/msg/Odometry"}}),
      robot, true);
  ASSERT_EQ(routing.routes.size(), 3u);
  EXPECT_EQ(routing.routes[0].bag_topic, "/imu");
  EXPECT_EQ(routing.routes[0].svr_topic, "/svr/real/imu");
  EXPECT_EQ(routing.routes[0].type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(routing.routes[0].message_count, 10u);
  EXPECT_EQ(routing.routes[1].svr_topic, "/svr/real/lidar/points");
  EXPECT_EQ(routing.routes[2].svr_topic, "/svr/real/wheel_odom");
  EXPECT_EQ(routing.routes[2].message_count, 12u);
  EXPECT_TRUE(routing.skipped.empty());
}

TEST(RouteReplayTopics, FollowsTheConfiguredDriverNames) {
  Ros2TopicMap robot;
  robot.imu = "/limo/imu";
  const ReplayRouting routing =
      RouteReplayTopics(BagWith({{"/imu", "sensor_msgs/msg/Imu"}, {"/limo/imu", "sensor_msgs/msg/Imu"}}), robot, true);
  ASSERT_EQ(routing.routes.size(), 1u);
  EXPECT_EQ(routing.routes[0].bag_topic, "/limo/imu");
  EXPECT_EQ(routing.routes[0].svr_topic, "/svr/real/imu");
  EXPECT_THAT(routing.skipped, ElementsAre("/imu"));
}

TEST(RouteReplayTopics, ReplaysSvrRealTopicsUnderTheirOwnNames) {
  const ReplayRouting routing = RouteReplayTopics(
      BagWith({{"/svr/real/imu", "sensor_msgs/msg/Imu"}, {"/svr/real/camera/image", "sensor_msgs/msg/Image"}}), {}, false);
  ASSERT_EQ(routing.routes.size(), 2u);
  EXPECT_EQ(routing.routes[0].svr_topic, "/svr/real/imu");
  EXPECT_EQ(routing.routes[1].svr_topic, "/svr/real/camera/image");
}

TEST(RouteReplayTopics, ReplaysTheSimsGroundTruthOnlyWhenAsked) {
  const bag::BagInfo bag =
      BagWith({{"/svr/real/imu", "sensor_msgs/msg/Imu"}, {"/svr/sim/ground_truth/odom", "nav_msgs/msg/Odometry"}});
  EXPECT_THAT(BagTopics(RouteReplayTopics(bag, {}, true)), ElementsAre("/svr/real/imu", "/svr/sim/ground_truth/odom"));
  const ReplayRouting without = RouteReplayTopics(bag, {}, false);
  EXPECT_THAT(BagTopics(without), ElementsAre("/svr/real/imu"));
  EXPECT_THAT(without.skipped, ElementsAre("/svr/sim/ground_truth/odom"));
}

TEST(RouteReplayTopics, SkipsAnotherRunsOutputsInTheBagsOrder) {
  const ReplayRouting routing = RouteReplayTopics(BagWith({{"/svr/drive/command", "svr_msgs/msg/DriveCommand"},
                                                           {"/svr/real/imu", "sensor_msgs/msg/Imu"},
                                                           {"/svr/virtual/camera/image", "sensor_msgs/msg/Image"},
                                                           {"/cmd_vel", "geometry_msgs/msg/Twist"},
                                                           {"/svr/realistic", "std_msgs/msg/String"}}),
                                                  {}, true);
  EXPECT_THAT(BagTopics(routing), ElementsAre("/svr/real/imu"));
  // "/svr/realistic" is not under "/svr/real/": the prefix ends with the slash.
  EXPECT_THAT(routing.skipped,
              ElementsAre("/svr/drive/command", "/svr/virtual/camera/image", "/cmd_vel", "/svr/realistic"));
}

TEST(RouteReplayTopics, ABagWithoutRobotTopicsRoutesNothing) {
  const ReplayRouting routing = RouteReplayTopics(BagWith({{"/chatter", "std_msgs/msg/String"}}), {}, true);
  EXPECT_TRUE(routing.routes.empty());
  EXPECT_THAT(routing.skipped, ElementsAre("/chatter"));
  EXPECT_TRUE(RouteReplayTopics(bag::BagInfo{}, {}, true).routes.empty());
}

TEST(ReplayPlayOptions, PlaysTheRoutedTopicsAsSvrBagPlayDoes) {
  ReplaySourceConfig config;
  config.rate = 2.0;
  config.start_offset_s = 1.5;
  config.loop = true;
  config.realtime_priority = 0;
  const ReplayRouting routing = RouteReplayTopics(
      BagWith({{"/imu", "sensor_msgs/msg/Imu"}, {"/tf", "tf2_msgs/msg/TFMessage"}, {"/svr/real/imu", "sensor_msgs/msg/Imu"}}),
      {}, true);
  const bag::PlayOptions options = ReplayPlayOptions(config, routing);
  EXPECT_EQ(options.rate, 2.0);
  EXPECT_EQ(options.start_offset_s, 1.5);
  EXPECT_TRUE(options.loop);
  EXPECT_EQ(options.realtime_priority, 0);
  EXPECT_EQ(options.own_thread_min_bytes, bag::PlayOptions::kLargeMessageBytes);
  EXPECT_THAT(options.topics, ElementsAre("/imu", "/svr/real/imu"));
  EXPECT_EQ(ReplayPlayOptions(ReplaySourceConfig{}, routing).realtime_priority,
            bag::PlayOptions::kDefaultRealtimePriority);
}

}  // namespace
}  // namespace svr::gateway
