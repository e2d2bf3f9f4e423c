#include "conversions.h"

#include <Eigen/Geometry>

#include "svr/msgs/geometry.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"

namespace svr::gateway {

DriveRequest ToDriveRequest(const svr_msgs::msg::DriveCommand& message) {
  DriveRequest request;
  request.source = static_cast<DriveSource>(message.source());
  request.steer = message.steer();
  request.throttle = message.throttle();
  request.brake = message.brake();
  request.command = message.command() <= svr_msgs::msg::DriveCommand_Constants::COMMAND_STRAIGHT
                        ? static_cast<HighLevelCommand>(message.command())
                        : HighLevelCommand::kFollowLane;
  request.stamp_ns = msgs::ToNanoseconds(message.header().stamp());
  return request;
}

std::optional<DriveMode> ToDriveMode(const svr_msgs::msg::DriveMode& message) {
  if (message.mode() > static_cast<std::uint8_t>(DriveMode::kAutoPolicy)) return std::nullopt;
  return static_cast<DriveMode>(message.mode());
}

svr_msgs::msg::DriveStatus ToDriveStatusMsg(const ArbiterOutput& output, DriveMode mode, std::uint64_t rejected,
                                            const std_msgs::msg::Header& header) {
  namespace constants = svr_msgs::msg::DriveStatus_Constants;
  svr_msgs::msg::DriveStatus message;
  message.header(header);
  switch (output.state) {
    case ArbiterState::kDriving:
      message.state(constants::STATE_DRIVING);
      break;
    case ArbiterState::kWatchdogStop:
      message.state(constants::STATE_WATCHDOG_STOP);
      break;
    case ArbiterState::kEstop:
      message.state(constants::STATE_ESTOP);
      break;
    case ArbiterState::kNoCommand:
      message.state(constants::STATE_NO_COMMAND);
      break;
  }
  message.source(static_cast<std::uint8_t>(output.source));
  message.mode(static_cast<std::uint8_t>(mode));
  message.rejected(rejected);
  message.steer(static_cast<float>(output.applied.steer));
  message.throttle(static_cast<float>(output.applied.throttle));
  message.brake(static_cast<float>(output.applied.brake));
  message.reason(output.reason);
  return message;
}

geometry_msgs::msg::Twist ToTwistMsg(const TwistCommand& twist) {
  geometry_msgs::msg::Twist message;
  message.linear().x(twist.linear_x_m_s);
  message.angular().z(twist.angular_z_rad_s);
  return message;
}

ackermann_msgs::msg::AckermannDriveStamped ToAckermannMsg(const AckermannCommand& command,
                                                          const std_msgs::msg::Header& header) {
  ackermann_msgs::msg::AckermannDriveStamped message;
  message.header(header);
  message.drive().steering_angle(static_cast<float>(command.steering_angle_rad));
  message.drive().speed(static_cast<float>(command.speed_m_s));
  return message;
}

sensor_msgs::msg::Imu ToImuMsg(const vehicle::ImuSample& sample, const std_msgs::msg::Header& header) {
  sensor_msgs::msg::Imu imu;
  imu.header(header);
  imu.orientation().w(1.0);
  imu.orientation_covariance()[0] = -1.0;  // REP 145: no orientation estimate
  imu.angular_velocity(msgs::ToVector3Msg(sample.gyro));
  imu.linear_acceleration(msgs::ToVector3Msg(sample.accel));
  return imu;
}

nav_msgs::msg::Odometry ToWheelOdometryMsg(const vehicle::PlanarPose& X_odom_base,
                                           const vehicle::WheelOdometrySample& sample,
                                           const std_msgs::msg::Header& header, const std::string& base_frame) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(X_odom_base.x, X_odom_base.y, 0);
  X.linear() = Eigen::AngleAxisd(X_odom_base.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return msgs::ToOdometryMsg(header, base_frame, X, Eigen::Vector3d(sample.speed_m_s, 0, 0),
                             Eigen::Vector3d(0, 0, sample.yaw_rate_rad_s));
}

rosgraph_msgs::msg::Clock ToClockMsg(Nanoseconds now_ns) {
  rosgraph_msgs::msg::Clock clock;
  clock.clock(msgs::ToTimeMsg(now_ns));
  return clock;
}

}  // namespace svr::gateway
