#include "conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/header.h"
#include "svr/msgs/time.h"

namespace svr::gateway {
namespace {

namespace command_values = svr_msgs::msg::DriveCommand_Constants;
namespace status_values = svr_msgs::msg::DriveStatus_Constants;

constexpr Nanoseconds kStampNs = 12'345'678'901;  // 12.345678901 s

svr_msgs::msg::DriveCommand Command(std::uint8_t source, std::uint8_t command) {
  svr_msgs::msg::DriveCommand message;
  message.header(msgs::MakeHeader(kStampNs, "base_link"));
  message.source(source);
  message.command(command);
  message.steer(-0.25f);
  message.throttle(0.5f);
  message.brake(0.125f);
  return message;
}

TEST(ToDriveRequest, CopiesEveryField) {
  const DriveRequest request = ToDriveRequest(Command(command_values::SOURCE_POLICY, command_values::COMMAND_LEFT));
  EXPECT_EQ(request.source, DriveSource::kPolicy);
  EXPECT_EQ(request.command, HighLevelCommand::kLeft);
  EXPECT_EQ(request.steer, -0.25);  // exact in float
  EXPECT_EQ(request.throttle, 0.5);
  EXPECT_EQ(request.brake, 0.125);
  EXPECT_EQ(request.stamp_ns, kStampNs);
  EXPECT_EQ(ToDriveRequest(Command(command_values::SOURCE_HUMAN, command_values::COMMAND_STRAIGHT)).command,
            HighLevelCommand::kStraight);
}

TEST(ToDriveRequest, AnUnknownCommandValueIsFollowLaneAndAnUnknownSourceStaysUnknownToTheArbiter) {
  const DriveRequest request = ToDriveRequest(Command(9, command_values::COMMAND_STRAIGHT + 1));
  EXPECT_EQ(request.command, HighLevelCommand::kFollowLane);
  EXPECT_EQ(static_cast<int>(request.source), 9);  // the arbiter rejects it as kSourceNotAllowed
}

TEST(ToDriveRequest, ABadStampThrows) {
  svr_msgs::msg::DriveCommand message = Command(command_values::SOURCE_HUMAN, 0);
  message.header().stamp().nanosec(1'000'000'000);
  EXPECT_THROW((void)ToDriveRequest(message), msgs::ConversionError);
}

TEST(ToDriveMode, AcceptsTheThreeModesOnly) {
  svr_msgs::msg::DriveMode message;
  message.mode(0);
  EXPECT_EQ(ToDriveMode(message), DriveMode::kManual);
  message.mode(2);
  EXPECT_EQ(ToDriveMode(message), DriveMode::kAutoPolicy);
  message.mode(3);
  EXPECT_EQ(ToDriveMode(message), std::nullopt);
}

TEST(ToDriveStatusMsg, MapsTheStateAndCopiesTheOutput) {
  ArbiterOutput output;
  output.state = ArbiterState::kWatchdogStop;
  output.source = DriveSource::kSafety;
  output.applied.steer = 0.25;
  output.applied.throttle = 0;
  output.applied.brake = 1;
  output.reason = "watchdog: no policy command for 0.250 s";
  const svr_msgs::msg::DriveStatus status =
      ToDriveStatusMsg(output, DriveMode::kAutoPolicy, 7, msgs::MakeHeader(kStampNs, "base_link"));
  EXPECT_EQ(status.state(), status_values::STATE_WATCHDOG_STOP);
  EXPECT_EQ(status.source(), command_values::SOURCE_SAFETY);
  EXPECT_EQ(status.mode(), static_cast<std::uint8_t>(DriveMode::kAutoPolicy));
  EXPECT_EQ(status.rejected(), 7u);
  EXPECT_EQ(status.steer(), 0.25f);
  EXPECT_EQ(status.brake(), 1.0f);
  EXPECT_EQ(status.reason(), output.reason);
  EXPECT_EQ(msgs::ToNanoseconds(status.header().stamp()), kStampNs);
  EXPECT_EQ(status.header().frame_id(), "base_link");

  // ArbiterState's values differ from the message's: each is mapped by name.
  const std::pair<ArbiterState, std::uint8_t> states[] = {
      {ArbiterState::kDriving, status_values::STATE_DRIVING},
      {ArbiterState::kWatchdogStop, status_values::STATE_WATCHDOG_STOP},
      {ArbiterState::kEstop, status_values::STATE_ESTOP},
      {ArbiterState::kNoCommand, status_values::STATE_NO_COMMAND},
  };
  for (const auto& [state, value] : states) {
    output.state = state;
    EXPECT_EQ(ToDriveStatusMsg(output, DriveMode::kManual, 0, {}).state(), value) << ToString(state);
  }
}

TEST(ToTwistMsg, SetsLinearXAndAngularZOnly) {
  const geometry_msgs::msg::Twist twist = ToTwistMsg({0.75, -0.5});
  EXPECT_EQ(twist.linear().x(), 0.75);
  EXPECT_EQ(twist.angular().z(), -0.5);
  EXPECT_EQ(twist.linear().y(), 0.0);
  EXPECT_EQ(twist.angular().x(), 0.0);
}

TEST(ToAckermannMsg, SetsSteeringAngleSpeedAndHeader) {
  const ackermann_msgs::msg::AckermannDriveStamped message =
      ToAckermannMsg({0.25, 1.5}, msgs::MakeHeader(kStampNs, "base_link"));
  EXPECT_EQ(message.drive().steering_angle(), 0.25f);
  EXPECT_EQ(message.drive().speed(), 1.5f);
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), kStampNs);
}

TEST(ToImuMsg, HasNoOrientationEstimate) {
  vehicle::ImuSample sample;
  sample.gyro = Eigen::Vector3d(0.1, 0.2, 0.3);
  sample.accel = Eigen::Vector3d(0, 0, 9.81);
  const sensor_msgs::msg::Imu imu = ToImuMsg(sample, msgs::MakeHeader(kStampNs, "imu_link"));
  EXPECT_EQ(imu.orientation_covariance()[0], -1.0);  // REP 145
  EXPECT_EQ(imu.orientation().w(), 1.0);
  EXPECT_EQ(imu.angular_velocity().z(), 0.3);
  EXPECT_EQ(imu.linear_acceleration().z(), 9.81);
  EXPECT_EQ(imu.header().frame_id(), "imu_link");
}

TEST(ToWheelOdometryMsg, PoseInOdomTwistInBase) {
  vehicle::PlanarPose X_odom_base;
  X_odom_base.x = 1.0;
  X_odom_base.y = 2.0;
  X_odom_base.yaw = M_PI / 2;
  vehicle::WheelOdometrySample sample;
  sample.speed_m_s = 0.5;
  sample.yaw_rate_rad_s = -0.1;
  const nav_msgs::msg::Odometry odom =
      ToWheelOdometryMsg(X_odom_base, sample, msgs::MakeHeader(kStampNs, "odom"), "base_link");
  EXPECT_EQ(odom.header().frame_id(), "odom");
  EXPECT_EQ(odom.child_frame_id(), "base_link");
  EXPECT_DOUBLE_EQ(odom.pose().pose().position().x(), 1.0);
  EXPECT_DOUBLE_EQ(odom.pose().pose().position().y(), 2.0);
  // A yaw of 90 degrees: q = (cos 45, 0, 0, sin 45).
  EXPECT_NEAR(odom.pose().pose().orientation().z(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(odom.pose().pose().orientation().w(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(odom.twist().twist().linear().x(), 0.5);
  EXPECT_EQ(odom.twist().twist().linear().y(), 0.0);
  EXPECT_EQ(odom.twist().twist().angular().z(), -0.1);
}

TEST(ToClockMsg, CarriesTheTime) {
  const rosgraph_msgs::msg::Clock clock = ToClockMsg(kStampNs);
  EXPECT_EQ(clock.clock().sec(), 12);
  EXPECT_EQ(clock.clock().nanosec(), 345'678'901u);
  EXPECT_THROW((void)ToClockMsg(-1), msgs::ConversionError);
}

}  // namespace
}  // namespace svr::gateway
