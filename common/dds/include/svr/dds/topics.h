#pragma once

#include <string>
#include <vector>

#include "svr/dds/qos.h"

namespace svr::dds {

/// One topic of the SVR system: the single place its name, type and QoS class are defined.
/// docs/topics.md is generated from this table (`svr docs topics`) and a test keeps the two
/// equal, so the documentation cannot drift from the code.
struct TopicSpec {
  const char* name;          ///< ROS 2 name, e.g. "/svr/real/imu"
  const char* ros_type;      ///< e.g. "sensor_msgs/msg/Imu"
  QosClass qos_class;
  const char* nominal_rate;  ///< design rate, e.g. "200 Hz", "on change"
  const char* producer;
  const char* consumers;
  const char* status;        ///< "implemented" or the issue that implements it
  const char* description;
};

namespace topics {
// Implemented now.
inline constexpr const char* kHeartbeat = "/svr/heartbeat";
inline constexpr const char* kClock = "/clock";
inline constexpr const char* kDemoImu = "/svr/demo/imu";
inline constexpr const char* kDemoLidar = "/svr/demo/lidar/points";
// Fixed by DESIGN.md; their services are still to come.
inline constexpr const char* kRealLidar = "/svr/real/lidar/points";
inline constexpr const char* kRealImu = "/svr/real/imu";
inline constexpr const char* kRealCameraImage = "/svr/real/camera/image";
inline constexpr const char* kRealCameraInfo = "/svr/real/camera/camera_info";
inline constexpr const char* kRealOdom = "/svr/coloc/real_odom";
inline constexpr const char* kVirtualOdom = "/svr/coloc/virtual_odom";
inline constexpr const char* kVirtualLidar = "/svr/virtual/lidar/points";
inline constexpr const char* kVirtualCameraImage = "/svr/virtual/camera/image";
inline constexpr const char* kVirtualCameraInstances = "/svr/virtual/camera/instances";
inline constexpr const char* kArCameraImage = "/svr/ar/camera/image";
inline constexpr const char* kDriveCommand = "/svr/drive/cmd";
inline constexpr const char* kTf = "/tf";
}  // namespace topics

/// Every topic SVR defines, implemented or planned, in documentation order.
const std::vector<TopicSpec>& KnownTopics();

/// docs/topics.md's table, rendered from KnownTopics().
std::string RenderTopicTable();

}  // namespace svr::dds
