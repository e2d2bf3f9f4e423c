#pragma once

#include <optional>
#include <string>

namespace svr::dds {

/// Maps a ROS 2 topic name to the DDS topic name ROS 2 uses for it:
/// "/svr/real/imu" -> "rt/svr/real/imu".
/// @throws std::invalid_argument if @p ros_name is not an absolute ROS 2 name
///         (leading '/', segments of [A-Za-z0-9_] not starting with a digit, no "//",
///         no trailing '/'); the message says which rule failed.
std::string ToDdsTopicName(const std::string& ros_name);

/// The ROS 2 topic name of a DDS topic ("rt/tf" -> "/tf"), or nullopt for DDS topics
/// that are not ROS 2 topics (services "rq/...", "rr/...", or plain DDS names).
std::optional<std::string> ToRosTopicName(const std::string& dds_name);

/// "sensor_msgs::msg::dds_::Imu_" -> "sensor_msgs/msg/Imu"; nullopt if not of that form.
std::optional<std::string> RosTypeNameFromDds(const std::string& dds_type_name);

/// "sensor_msgs/msg/Imu" -> "sensor_msgs::msg::dds_::Imu_"; nullopt if not pkg/msg/Name.
std::optional<std::string> DdsTypeNameFromRos(const std::string& ros_type_name);

}  // namespace svr::dds
