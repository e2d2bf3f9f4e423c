#pragma once

// The gateway's message conversions: DDS messages <-> the core's types. Generic ones (time,
// headers, geometry, clouds, images, camera info, odometry) are common/msgs' (svr/msgs/*.h);
// these are the gateway's own messages and the sim source's samples.

#include <optional>
#include <string>

#include "ackermann_msgs/msg/AckermannDriveStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/Imu.h"
#include "std_msgs/msg/Header.h"
#include "svr/base/time.h"
#include "svr/gateway/command_arbiter.h"
#include "svr/gateway/ros2_topic_map.h"
#include "svr/vehicle/imu_model.h"
#include "svr/vehicle/wheel_odometry.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveMode.h"
#include "svr_msgs/msg/DriveStatus.h"

namespace svr::gateway {

/// The request a DriveCommand makes. The source value is cast as it is (the arbiter rejects
/// values that are not a DriveSource); a command value beyond COMMAND_STRAIGHT reads as
/// kFollowLane.
/// @throws msgs::ConversionError for a stamp that is not a time (msgs::ToNanoseconds).
DriveRequest ToDriveRequest(const svr_msgs::msg::DriveCommand& message);

/// The mode a DriveMode message selects; nullopt if its value is not a DriveMode.
std::optional<DriveMode> ToDriveMode(const svr_msgs::msg::DriveMode& message);

/// The /svr/drive/status message for the arbiter's @p output, its @p mode and its count of
/// @p rejected commands.
svr_msgs::msg::DriveStatus ToDriveStatusMsg(const ArbiterOutput& output, DriveMode mode, std::uint64_t rejected,
                                            const std_msgs::msg::Header& header);

/// A /cmd_vel Twist: linear.x and angular.z of @p twist, the rest zero.
geometry_msgs::msg::Twist ToTwistMsg(const TwistCommand& twist);

/// An AckermannDriveStamped with @p command's steering angle and speed (float, as the message).
ackermann_msgs::msg::AckermannDriveStamped ToAckermannMsg(const AckermannCommand& command,
                                                          const std_msgs::msg::Header& header);

/// An Imu of @p sample's angular rate and specific force, with no orientation estimate
/// (REP 145: orientation_covariance[0] = -1, orientation the identity).
sensor_msgs::msg::Imu ToImuMsg(const vehicle::ImuSample& sample, const std_msgs::msg::Header& header);

/// The wheel odometry message: @p X_odom_base (dead-reckoned) in header.frame_id, the twist of
/// @p sample (speed along base x, yaw rate about base z) in @p base_frame.
/// @throws msgs::ConversionError as msgs::ToOdometryMsg.
nav_msgs::msg::Odometry ToWheelOdometryMsg(const vehicle::PlanarPose& X_odom_base,
                                           const vehicle::WheelOdometrySample& sample,
                                           const std_msgs::msg::Header& header, const std::string& base_frame);

/// A /clock message at @p now_ns.
/// @throws msgs::ConversionError as msgs::ToTimeMsg.
rosgraph_msgs::msg::Clock ToClockMsg(Nanoseconds now_ns);

}  // namespace svr::gateway
