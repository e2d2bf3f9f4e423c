#include "svr/gateway/gateway_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace svr::gateway {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

GatewayConfig Parse(const std::string& yaml) {
  return GatewayConfig::FromConfig(ConfigNode::FromString(yaml, "/cfg/gateway.yaml"));
}

TEST(GatewayConfig, ReadsTheShippedFile) {
  const GatewayConfig c = GatewayConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/sensor_gateway.yaml");
  EXPECT_EQ(c.source, SourceKind::kSim);
  EXPECT_EQ(c.status_rate_hz, 50);
  EXPECT_EQ(c.arbitration.initial_mode, DriveMode::kAutoExpert);
  ASSERT_TRUE(c.sim.has_value());
  EXPECT_EQ(c.wait_for_command_s, 30);
  EXPECT_EQ(c.replay.realtime_priority, 10);
  EXPECT_EQ(c.ros2.command_output, CommandOutput::kTwist);
}

TEST(GatewayConfig, DefaultsForAbsentSections) {
  const GatewayConfig c = Parse("source: ros2\n");
  EXPECT_EQ(c.source, SourceKind::kRos2);
  EXPECT_EQ(c.status_rate_hz, 50);
  EXPECT_FALSE(c.sim.has_value());
  EXPECT_EQ(c.wait_for_command_s, 30);
  EXPECT_EQ(c.replay.bag, "");
  EXPECT_EQ(c.replay.rate, 1.0);
  EXPECT_EQ(c.replay.start_offset_s, 0.0);
  EXPECT_FALSE(c.replay.loop);
  EXPECT_TRUE(c.replay.ground_truth);
  EXPECT_EQ(c.replay.realtime_priority, bag::PlayOptions::kDefaultRealtimePriority);
  EXPECT_EQ(c.ros2.scan, "");
  EXPECT_EQ(c.ros2.command_output, CommandOutput::kTwist);
  EXPECT_EQ(c.ros2.topics.imu, "/imu");
}

TEST(GatewayConfig, ReadsTheReplaySectionWithTheBagRelativeToTheFile) {
  const GatewayConfig c = Parse(
      "source: replay\n"
      "replay: {bag: ../bags/run1, rate: 2.0, start_offset_s: 3.5, loop: true, ground_truth: false, "
      "realtime_priority: 0}\n");
  EXPECT_EQ(c.source, SourceKind::kReplay);
  EXPECT_EQ(c.replay.bag, "/bags/run1");
  EXPECT_EQ(c.replay.rate, 2.0);
  EXPECT_EQ(c.replay.start_offset_s, 3.5);
  EXPECT_TRUE(c.replay.loop);
  EXPECT_FALSE(c.replay.ground_truth);
  EXPECT_EQ(c.replay.realtime_priority, 0);
  EXPECT_EQ(Parse("source: replay\nreplay: {bag: /abs/bag}\n").replay.bag, "/abs/bag");
}

TEST(GatewayConfig, ReadsTheRos2Section) {
  const GatewayConfig c = Parse("source: ros2\nros2: {scan: /scan, command_output: ackermann, imu: /limo/imu}\n");
  EXPECT_EQ(c.ros2.scan, "/scan");
  EXPECT_EQ(c.ros2.command_output, CommandOutput::kAckermann);
  EXPECT_EQ(c.ros2.topics.imu, "/limo/imu");
}

TEST(GatewayConfig, AnotherSourceLeavesTheShippedSimSectionAlone) {
  // Switching the shipped file to the robot's source by changing `source` alone.
  const GatewayConfig ros2 = Parse("source: ros2\nsim: {scenario: s.yaml, wait_for_command_s: 0}\n");
  EXPECT_EQ(ros2.source, SourceKind::kRos2);
  EXPECT_FALSE(ros2.sim.has_value());
  const GatewayConfig replay = Parse("source: replay\nreplay: {bag: b}\nsim: {scenario: s.yaml}\n");
  EXPECT_EQ(replay.source, SourceKind::kReplay);
  EXPECT_FALSE(replay.sim.has_value());
}

TEST(GatewayConfig, ReadsWaitForCommandFromTheSimSection) {
  const GatewayConfig c = Parse("sim: {world: w.yaml, wait_for_command_s: 5}\n");
  ASSERT_TRUE(c.sim.has_value());
  EXPECT_EQ(c.sim->world_path, "/cfg/w.yaml");
  EXPECT_EQ(c.wait_for_command_s, 5);
}

TEST(GatewayConfig, ErrorsNameKeyLineAndValue) {
  EXPECT_THAT([] { Parse("source: robot\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "/cfg/gateway.yaml: key 'source' (line 1): 'robot' is not a source: use sim, ros2 or replay")));
  EXPECT_THAT([] { Parse("source: sim\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("source is sim but there is no sim section")));
  EXPECT_THAT([] { Parse("source: replay\nreplay: {rate: 1.0}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'replay' (line 2): source is replay but replay.bag names no bag")));
  EXPECT_THAT([] { Parse("source: ros2\nros2: {command_output: tank}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'ros2.command_output' (line 2): 'tank' is not an output: use twist or ackermann")));
  EXPECT_THAT([] { Parse("source: ros2\nros2: {scan: scan}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'ros2.scan' (line 2): 'scan' is not an absolute ROS 2 topic name")));
}

TEST(GatewayConfig, RangesAreChecked) {
  EXPECT_THAT([] { Parse("source: ros2\nstatus_rate_hz: 0.5\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'status_rate_hz' (line 2)")));
  EXPECT_THAT([] { Parse("source: sim\nsim: {world: w.yaml, wait_for_command_s: 3601}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'sim.wait_for_command_s' (line 2)")));
  EXPECT_THAT([] { Parse("source: replay\nreplay: {bag: b, rate: 0}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'replay.rate' (line 2)")));
  EXPECT_THAT([] { Parse("source: replay\nreplay: {bag: b, start_offset_s: -1}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'replay.start_offset_s' (line 2)")));
  EXPECT_THAT([] { Parse("source: replay\nreplay: {bag: b, realtime_priority: 100}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'replay.realtime_priority' (line 2)")));
}

TEST(GatewayConfig, UnknownKeysAnywhereAreRejected) {
  EXPECT_THAT([] { Parse("source: ros2\nstatus_rate: 50\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown key 'status_rate' (line 2)")));
  EXPECT_THAT([] { Parse("source: replay\nreplay: {bag: b, looped: true}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown key 'replay.looped' (line 2)")));
}

TEST(GatewayConfig, StatusPeriodIsTheRateRoundedToNanoseconds) {
  GatewayConfig c;
  EXPECT_EQ(c.StatusPeriodNs(), 20'000'000);  // 50 Hz
  c.status_rate_hz = 3;
  EXPECT_EQ(c.StatusPeriodNs(), 333'333'333);  // 1e9 / 3 = 333333333.3
  c.status_rate_hz = 7;
  EXPECT_EQ(c.StatusPeriodNs(), 142'857'143);  // 1e9 / 7 = 142857142.86, rounded up
}

TEST(Ros2SourceConfig, RelaysEverySensorWithoutAScan) {
  const Ros2SourceConfig config;
  const std::vector<TopicRoute> routes = config.RelayedRoutes();
  ASSERT_EQ(routes.size(), config.topics.SensorRoutes().size());
  EXPECT_EQ(routes[0].to, config.topics.svr_lidar_points);
}

TEST(Ros2SourceConfig, AScanReplacesTheLidarCloudRelay) {
  Ros2SourceConfig config;
  config.scan = "/scan";
  const std::vector<TopicRoute> routes = config.RelayedRoutes();
  ASSERT_EQ(routes.size(), config.topics.SensorRoutes().size() - 1);
  for (const TopicRoute& route : routes) EXPECT_NE(route.to, config.topics.svr_lidar_points) << route.from;
  EXPECT_EQ(routes[0].from, config.topics.imu);
}

}  // namespace
}  // namespace svr::gateway
