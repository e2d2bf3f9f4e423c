#include "svr/dds/topics.h"

#include <sstream>

namespace svr::dds {

const std::vector<TopicSpec>& KnownTopics() {
  using namespace topics;
  static const std::vector<TopicSpec> kTopics = {
      {kHeartbeat, "svr_msgs/msg/Heartbeat", QosClass::kState, "1 Hz", "every SVR process", "monitoring, recorder",
       "implemented", "liveness, health and drop counters of one process"},
      {kClock, "rosgraph_msgs/msg/Clock", QosClass::kSensor, "sensor rate", "sensor gateway (sim source)",
       "every process with use_sim_time", "implemented (consumer side)", "simulation time"},
      {kDemoImu, "sensor_msgs/msg/Imu", QosClass::kSensor, "200 Hz", "svr_demo_sensors", "svr topic tools",
       "implemented", "synthetic IMU for trying the runtime"},
      {kDemoLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "10 Hz", "svr_demo_sensors", "svr topic tools",
       "implemented", "synthetic 16-beam lidar (x y z intensity ring time)"},
      {kRealLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "10-20 Hz", "sensor gateway",
       "colocation, recorder", "issue 4", "real lidar scan with per-point ring and time"},
      {kRealImu, "sensor_msgs/msg/Imu", QosClass::kSensor, "200 Hz", "sensor gateway", "colocation, recorder",
       "issue 4", "real IMU"},
      {kRealCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "30 Hz", "sensor gateway",
       "synthesis, policy, recorder", "issue 4", "real camera image"},
      {kRealCameraInfo, "sensor_msgs/msg/CameraInfo", QosClass::kStatic, "on change", "sensor gateway",
       "synthesis, virtual world", "issue 4", "real camera intrinsics"},
      {kRealOdom, "nav_msgs/msg/Odometry", QosClass::kState, "IMU rate", "colocation", "policy, recorder",
       "issue 6", "real pose in the real odometry frame"},
      {kVirtualOdom, "nav_msgs/msg/Odometry", QosClass::kState, "IMU rate", "colocation", "virtual world, recorder",
       "issue 6", "the twin's pose in the virtual world frame"},
      {kVirtualLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "lidar rate", "virtual world",
       "colocation, recorder", "issue 4", "noise-free virtual lidar at the twin's pose"},
      {kVirtualCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "camera rate", "virtual world",
       "synthesis, recorder", "issue 4", "virtual camera RGB"},
      {kVirtualCameraInstances, "sensor_msgs/msg/Image", QosClass::kSensor, "camera rate", "virtual world",
       "synthesis, recorder", "issue 4", "instance id per pixel (16UC1)"},
      {kArCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "camera rate", "synthesis", "policy, recorder",
       "issue 7", "real image with virtual objects composited"},
      {kDriveCommand, "svr_msgs/msg/DriveCommand", QosClass::kState, "20-50 Hz", "policy (expert, learned, human)",
       "sensor gateway, recorder", "issue 4", "steer, throttle, brake, high-level command, source"},
      {kTf, "tf2_msgs/msg/TFMessage", QosClass::kSensor, "scan rate", "colocation", "ROS 2 tools", "issue 6",
       "virtual<-real transform for rviz2 and friends"},
  };
  return kTopics;
}

std::string RenderTopicTable() {
  std::ostringstream out;
  out << "| topic | type | QoS class | nominal rate | producer | consumers | status | description |\n";
  out << "|---|---|---|---|---|---|---|---|\n";
  for (const TopicSpec& topic : KnownTopics()) {
    TopicQos qos;
    qos.qos_class = topic.qos_class;
    out << "| `" << topic.name << "` | `" << topic.ros_type << "` | " << qos.ClassName() << " | " << topic.nominal_rate
        << " | " << topic.producer << " | " << topic.consumers << " | " << topic.status << " | " << topic.description
        << " |\n";
  }
  return out.str();
}

}  // namespace svr::dds
