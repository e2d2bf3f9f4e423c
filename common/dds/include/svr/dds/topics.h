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
  /// Present during every closed-loop run on the simulated worlds (`deploy/run_scenario.sh`);
  /// a test runs one and checks `svr topic list` shows exactly these.
  bool in_sim_run = false;
};

namespace topics {
inline constexpr const char* kHeartbeat = "/svr/heartbeat";
inline constexpr const char* kClock = "/clock";
inline constexpr const char* kDemoImu = "/svr/demo/imu";
inline constexpr const char* kDemoLidar = "/svr/demo/lidar/points";
// The robot's sensors as the sensor gateway publishes them (sim, ros2 or replay source).
inline constexpr const char* kRealLidar = "/svr/real/lidar/points";
inline constexpr const char* kRealImu = "/svr/real/imu";
inline constexpr const char* kRealCameraImage = "/svr/real/camera/image";
inline constexpr const char* kRealCameraInfo = "/svr/real/camera/camera_info";
inline constexpr const char* kRealWheelOdom = "/svr/real/wheel_odom";
// Ground truth of the sim source: for evaluation only, never for a service's own estimate.
inline constexpr const char* kSimGroundTruthOdom = "/svr/sim/ground_truth/odom";
inline constexpr const char* kSimVirtualFromReal = "/svr/sim/ground_truth/virtual_from_real";
// Drive commands and their arbitration.
inline constexpr const char* kDriveCommand = "/svr/drive/cmd";
inline constexpr const char* kDriveMode = "/svr/drive/mode";
inline constexpr const char* kEmergencyStop = "/svr/drive/estop";
inline constexpr const char* kDriveStatus = "/svr/drive/status";
inline constexpr const char* kRouteCommand = "/svr/route/command";
// Colocation.
inline constexpr const char* kRealOdom = "/svr/coloc/real_odom";
inline constexpr const char* kVirtualOdom = "/svr/coloc/virtual_odom";
inline constexpr const char* kColocationStatus = "/svr/coloc/status";
inline constexpr const char* kVirtualFromReal = "/svr/coloc/virtual_from_real";
inline constexpr const char* kTf = "/tf";
// The virtual world.
inline constexpr const char* kVirtualLidar = "/svr/virtual/lidar/points";
inline constexpr const char* kVirtualLidarPose = "/svr/virtual/lidar/pose";
inline constexpr const char* kVirtualCameraImage = "/svr/virtual/camera/image";
inline constexpr const char* kVirtualCameraDepth = "/svr/virtual/camera/depth";
inline constexpr const char* kVirtualCameraInstances = "/svr/virtual/camera/instances";
inline constexpr const char* kVirtualCameraPose = "/svr/virtual/camera/pose";
inline constexpr const char* kVirtualCameraInfo = "/svr/virtual/camera/camera_info";
inline constexpr const char* kVirtualObstacles = "/svr/virtual/obstacles";
inline constexpr const char* kVirtualTrafficLights = "/svr/virtual/traffic_lights";
inline constexpr const char* kVirtualCollisions = "/svr/virtual/collisions";
inline constexpr const char* kScenarioState = "/svr/virtual/scenario_state";
inline constexpr const char* kVirtualStaticMap = "/svr/virtual/static_map";
// Synthesis.
inline constexpr const char* kArCameraImage = "/svr/ar/camera/image";
inline constexpr const char* kSynthesisReport = "/svr/synthesis/report";
}  // namespace topics

/// Frame ids in headers (REP 105 names where ROS has one).
namespace frames {
inline constexpr const char* kBase = "base_link";
inline constexpr const char* kOdom = "odom";  ///< wheel odometry's dead-reckoning frame
inline constexpr const char* kImu = "imu_link";
inline constexpr const char* kLidar = "lidar_link";
inline constexpr const char* kCamera = "camera_optical_frame";  ///< z forward, x right, y down
inline constexpr const char* kPhysicalWorld = "physical_world";  ///< the sim's ground-truth frame
inline constexpr const char* kVirtualWorld = "virtual_world";    ///< the twin's world frame
}  // namespace frames

/// Every topic SVR defines, implemented or planned, in documentation order.
const std::vector<TopicSpec>& KnownTopics();

/// The entry for @p name. @throws std::out_of_range for a topic the table does not define.
const TopicSpec& FindTopic(const std::string& name);

/// The QoS every endpoint of @p name starts from: its class's defaults (qos.h). Endpoints
/// that need more (a deadline, a deeper history) adjust the returned value.
/// @throws std::out_of_range as FindTopic.
TopicQos QosOf(const std::string& name);

/// docs/topics.md's table, rendered from KnownTopics().
std::string RenderTopicTable();

}  // namespace svr::dds
