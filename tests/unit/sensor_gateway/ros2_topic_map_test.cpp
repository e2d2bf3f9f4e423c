#include "svr/gateway/ros2_topic_map.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace svr::gateway {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Ros2TopicMap, DefaultsAreTheLimoDriversAndValid) {
  const Ros2TopicMap map;
  EXPECT_NO_THROW(map.Validate());
  const std::vector<TopicRoute> routes = map.SensorRoutes();
  ASSERT_EQ(routes.size(), 5u);
  EXPECT_EQ(routes[0].from, "/points");
  EXPECT_EQ(routes[0].to, "/svr/real/lidar/points");
  EXPECT_EQ(routes[1].from, "/imu");
  EXPECT_EQ(routes[1].to, "/svr/real/imu");
  EXPECT_EQ(routes[2].from, "/camera/color/image_raw");
  EXPECT_EQ(routes[3].to, "/svr/real/camera/camera_info");
  EXPECT_EQ(routes[4].type, "nav_msgs/msg/Odometry");
  EXPECT_EQ(map.cmd_vel, "/cmd_vel");
}

TEST(Ros2TopicMap, TopicNameRules) {
  std::string why;
  EXPECT_TRUE(IsValidTopicName("/limo/imu_data2", &why));
  EXPECT_FALSE(IsValidTopicName("imu", &why));
  EXPECT_THAT(why, HasSubstr("absolute"));
  EXPECT_FALSE(IsValidTopicName("/imu/", &why));
  EXPECT_FALSE(IsValidTopicName("/a//b", &why));
  EXPECT_FALSE(IsValidTopicName("/a/2b", &why));
  EXPECT_THAT(why, HasSubstr("digit"));
  EXPECT_FALSE(IsValidTopicName("/a b", &why));
  EXPECT_THAT(why, HasSubstr("' '"));
  EXPECT_FALSE(IsValidTopicName("/a__b", &why));
  EXPECT_FALSE(IsValidTopicName("/~/x", &why));
  EXPECT_FALSE(IsValidTopicName("", &why));
  EXPECT_FALSE(IsValidTopicName("/", &why));
}

TEST(Ros2TopicMap, LoadsOverridesAndRejectsBadNames) {
  const Ros2TopicMap map = Ros2TopicMap::FromConfig(
      ConfigNode::FromString("imu: /limo/imu\nlidar_points: /velodyne_points\n", "ros2.yaml"));
  EXPECT_EQ(map.imu, "/limo/imu");
  EXPECT_EQ(map.lidar_points, "/velodyne_points");
  EXPECT_EQ(map.odom, "/odom");
  EXPECT_THAT([] { (void)Ros2TopicMap::FromConfig(ConfigNode::FromString("odom: odom\n", "ros2.yaml")); },
              ThrowsMessage<ConfigError>(HasSubstr("ros2.yaml: key 'odom' (line 1): topic name 'odom' must be absolute")));
  EXPECT_THAT([] { (void)Ros2TopicMap::FromConfig(ConfigNode::FromString("imu: /svr/real/imu\n", "ros2.yaml")); },
              ThrowsMessage<ConfigError>(HasSubstr("'/svr/real/imu' is already used by imu")));
  Ros2TopicMap outside;
  outside.svr_imu = "/real/imu";
  EXPECT_THAT([&] { outside.Validate(); }, ThrowsMessage<ConfigError>(HasSubstr("svr_imu: SVR topic '/real/imu' must be under /svr/")));
}

TEST(TwistFromCommand, FollowsTheBicycleModelAndTheAckermannConvention) {
  const vehicle::VehicleParams params;  // L = 0.2 m, max steer 0.4084 rad
  vehicle::ActuatorCommand cmd;
  cmd.throttle = 1;
  cmd.steer = 0.5;
  // From 0.5 m/s, full throttle for 0.05 s: a = 1 - 0.2 rolling - 0.1 * v drag ~ 0.75 m/s^2.
  const TwistCommand twist = TwistFromCommand(cmd, 0.5, params, 0.05);
  EXPECT_NEAR(twist.linear_x_m_s, 0.5 + 0.75 * 0.05, 1e-3);
  const double delta = 0.5 * params.max_steer_rad;
  EXPECT_NEAR(twist.angular_z_rad_s, twist.linear_x_m_s * std::tan(delta) / 0.2, 1e-12);
  EXPECT_GT(twist.angular_z_rad_s, 0);  // left

  // Full brake from 0.1 m/s stops within the horizon and never reverses: no yaw rate either.
  vehicle::ActuatorCommand stop;
  stop.brake = 1;
  stop.steer = -1;
  const TwistCommand stopped = TwistFromCommand(stop, 0.1, params, 0.1);
  EXPECT_EQ(stopped.linear_x_m_s, 0.0);
  EXPECT_EQ(stopped.angular_z_rad_s, 0.0);

  // At the speed limit a full right turn gives the tightest circle: w = v / R_min.
  vehicle::ActuatorCommand right;
  right.throttle = 1;
  right.steer = -1;
  const TwistCommand turn = TwistFromCommand(right, 1.0, params, 0.05);
  EXPECT_DOUBLE_EQ(turn.linear_x_m_s, 1.0);
  EXPECT_NEAR(turn.angular_z_rad_s, -1.0 / params.MinTurningRadius(), 1e-12);
}

TEST(TwistFromCommand, RejectsBadInputs) {
  const vehicle::VehicleParams params;
  EXPECT_THAT([&] { (void)TwistFromCommand({}, std::nan(""), params, 0.05); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("current_speed_m_s must be finite")));
  EXPECT_THAT([&] { (void)TwistFromCommand({}, 0, params, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("horizon_s must be in (0, 1]")));
  vehicle::ActuatorCommand nan_steer;
  nan_steer.steer = std::nan("");
  EXPECT_THROW((void)TwistFromCommand(nan_steer, 0, params, 0.05), std::invalid_argument);
}


TEST(AckermannFromCommand, SteersToTheCommandedAngleAtTheTwistsSpeed) {
  const vehicle::VehicleParams params;
  vehicle::ActuatorCommand command;
  command.steer = -0.5;
  command.throttle = 1;
  const TwistCommand twist = TwistFromCommand(command, 1.0, params, 0.05);
  const AckermannCommand ackermann = AckermannFromCommand(command, twist, params);
  EXPECT_DOUBLE_EQ(ackermann.steering_angle_rad, -0.5 * params.max_steer_rad);  // -0.2042 rad
  EXPECT_DOUBLE_EQ(ackermann.speed_m_s, twist.linear_x_m_s);
}

}  // namespace
}  // namespace svr::gateway
