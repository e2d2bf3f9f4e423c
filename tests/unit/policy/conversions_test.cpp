// The policy node's message conversions: odometry to the ego (and its non-finite check),
// obstacles and lights, and the drive, route, e-stop and drive-mode messages.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "conversions.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::policy {
namespace {

using ::testing::ThrowsMessage;

constexpr double kPi = 3.14159265358979323846;

geometry_msgs::msg::Pose PoseAt(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, 0.1);
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return msgs::ToPoseMsg(X);
}

TEST(PolicyConversions, EgoStateIsThePlanarPoseStampAndForwardSpeed) {
  nav_msgs::msg::Odometry odom;
  odom.header().stamp(msgs::ToTimeMsg(1'500'000'000));
  odom.pose().pose(PoseAt(1.0, -2.0, 0.5));
  odom.twist().twist().linear().x(0.42);
  const EgoState ego = ToEgoState(odom);
  EXPECT_EQ(ego.stamp_ns, 1'500'000'000);
  EXPECT_NEAR(ego.pose.x, 1.0, 1e-12);
  EXPECT_NEAR(ego.pose.y, -2.0, 1e-12);
  EXPECT_NEAR(ego.pose.yaw, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(ego.speed_mps, 0.42);
}

TEST(PolicyConversions, EgoStateRefusesANonFinitePositionOrSpeed) {
  nav_msgs::msg::Odometry odom;
  odom.pose().pose(PoseAt(1.0, 0.0, 0.0));
  odom.pose().pose().position().z(std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT([&] { ToEgoState(odom); }, ThrowsMessage<std::invalid_argument>("non-finite ego pose"));
  odom.pose().pose(PoseAt(1.0, 0.0, 0.0));
  odom.twist().twist().linear().x(std::numeric_limits<double>::infinity());
  EXPECT_THAT([&] { ToEgoState(odom); }, ThrowsMessage<std::invalid_argument>("non-finite ego pose"));
}

TEST(PolicyConversions, ObstaclesKeepIdPoseSizeAndVelocityInOrder) {
  svr_msgs::msg::ObstacleArray message;
  svr_msgs::msg::Obstacle first;
  first.id("cutter");
  first.pose(PoseAt(2.0, 3.0, kPi / 2));
  first.size().x(0.4);
  first.size().y(0.2);
  first.velocity().x(0.1);
  first.velocity().y(-0.3);
  message.obstacles().push_back(first);
  svr_msgs::msg::Obstacle second;
  second.id("parked");
  second.pose(PoseAt(0.0, 0.0, 0.0));
  message.obstacles().push_back(second);
  const std::vector<Obstacle> obstacles = ToObstacles(message);
  ASSERT_EQ(obstacles.size(), 2U);
  EXPECT_EQ(obstacles[0].id, "cutter");
  EXPECT_NEAR(obstacles[0].pose.yaw, kPi / 2, 1e-12);
  EXPECT_NEAR(obstacles[0].pose.x, 2.0, 1e-12);
  EXPECT_TRUE(obstacles[0].size.isApprox(Eigen::Vector2d(0.4, 0.2)));
  EXPECT_TRUE(obstacles[0].velocity_W.isApprox(Eigen::Vector2d(0.1, -0.3)));
  EXPECT_EQ(obstacles[1].id, "parked");
}

TEST(PolicyConversions, UnknownLightStatesAreRed) {
  EXPECT_EQ(ToLightState(svr_msgs::msg::TrafficLight_Constants::STATE_GREEN), world::LightState::kGreen);
  EXPECT_EQ(ToLightState(svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW), world::LightState::kYellow);
  EXPECT_EQ(ToLightState(svr_msgs::msg::TrafficLight_Constants::STATE_RED), world::LightState::kRed);
  EXPECT_EQ(ToLightState(200), world::LightState::kRed);
}

TEST(PolicyConversions, DriveCommandCarriesStampActuatorsCommandAndSource) {
  vehicle::ActuatorCommand actuators;
  actuators.steer = -0.25;
  actuators.throttle = 0.5;
  actuators.brake = 0;
  const svr_msgs::msg::DriveCommand message =
      ToDriveCommandMsg(2'000'000'001, actuators, HighLevelCommand::kLeft, DriveSourceOf("expert"));
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), 2'000'000'001);
  EXPECT_EQ(message.header().frame_id(), "base_link");
  EXPECT_FLOAT_EQ(message.steer(), -0.25F);
  EXPECT_FLOAT_EQ(message.throttle(), 0.5F);
  EXPECT_FLOAT_EQ(message.brake(), 0.0F);
  EXPECT_EQ(message.command(), static_cast<std::uint8_t>(HighLevelCommand::kLeft));
  EXPECT_EQ(message.source(), svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT);
  EXPECT_EQ(DriveSourceOf("cruise"), svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT);
  EXPECT_EQ(DriveSourceOf("teleop"), svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
  EXPECT_EQ(DriveSourceOf("cil"), svr_msgs::msg::DriveCommand_Constants::SOURCE_POLICY);
}

TEST(PolicyConversions, CameraImagesAreRgbWithTheirStampAndOtherEncodingsRefused) {
  const cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));  // B G R
  const sensor_msgs::msg::Image message = msgs::ToImageMsg(bgr, "bgr8", msgs::MakeHeader(1'500'000'000, "camera"));
  const CameraImage image = ToCameraImage(message);
  EXPECT_EQ(image.stamp_ns, 1'500'000'000);
  ASSERT_EQ(image.rgb.type(), CV_8UC3);
  EXPECT_EQ(image.rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(30, 20, 10));  // R G B
  EXPECT_TRUE(IsCameraEncoding("rgb8"));
  EXPECT_FALSE(IsCameraEncoding("mono8"));
  const cv::Mat grey(2, 3, CV_8UC1, cv::Scalar(1));
  EXPECT_THAT([&] { ToCameraImage(msgs::ToImageMsg(grey, "mono8", msgs::MakeHeader(0, "camera"))); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("camera image encoding 'mono8' is not rgb8 or bgr8")));
}

TEST(PolicyConversions, RouteCommandCarriesTheReport) {
  RouteReport report;
  report.command = HighLevelCommand::kRight;
  report.junction = "x_west";
  report.distance_to_junction_m = 1.25;
  report.progress_m = 2.0;
  report.length_m = 30.0;
  const svr_msgs::msg::RouteCommand message = ToRouteCommandMsg(report, 7'000'000'000);
  EXPECT_EQ(message.command(), static_cast<std::uint8_t>(HighLevelCommand::kRight));
  EXPECT_EQ(message.junction(), "x_west");
  EXPECT_DOUBLE_EQ(message.distance_to_junction(), 1.25);
  EXPECT_DOUBLE_EQ(message.route_progress(), 2.0);
  EXPECT_DOUBLE_EQ(message.route_length(), 30.0);
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), 7'000'000'000);
}

TEST(PolicyConversions, JoystickEStopAndModeMessagesNameTheirSource) {
  const svr_msgs::msg::EmergencyStop estop = ToJoystickEStopMsg(3'000'000'000, "svr_policy");
  EXPECT_TRUE(estop.engaged());
  EXPECT_EQ(estop.reason(), "e-stop button on the joystick");
  EXPECT_EQ(estop.source(), "svr_policy");
  EXPECT_EQ(msgs::ToNanoseconds(estop.header().stamp()), 3'000'000'000);
  const svr_msgs::msg::DriveMode manual = ToJoystickDriveModeMsg(3'000'000'000, true, "svr_policy");
  EXPECT_EQ(manual.mode(), svr_msgs::msg::DriveMode_Constants::MODE_MANUAL);
  EXPECT_EQ(manual.requested_by(), "svr_policy (joystick mode button)");
  EXPECT_EQ(ToJoystickDriveModeMsg(3'000'000'000, false, "svr_policy").mode(),
            svr_msgs::msg::DriveMode_Constants::MODE_AUTO_EXPERT);
}

}  // namespace
}  // namespace svr::policy
