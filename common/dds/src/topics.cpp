#include "svr/dds/topics.h"

#include <sstream>
#include <stdexcept>

namespace svr::dds {

const std::vector<TopicSpec>& KnownTopics() {
  using namespace topics;
  constexpr bool kInSimRun = true;
  constexpr const char* kDone = "implemented";
  static const std::vector<TopicSpec> kTopics = {
      {kHeartbeat, "svr_msgs/msg/Heartbeat", QosClass::kState, "1 Hz", "every SVR process", "monitoring, recorder",
       kDone, "liveness, health and drop counters of one process", kInSimRun},
      {kClock, "rosgraph_msgs/msg/Clock", QosClass::kSensor, "IMU rate", "sensor gateway (sim source)",
       "every process with use_sim_time", kDone, "simulation time", kInSimRun},
      {kDemoImu, "sensor_msgs/msg/Imu", QosClass::kSensor, "200 Hz", "svr_demo_sensors", "svr topic tools", kDone,
       "synthetic IMU for trying the runtime"},
      {kDemoLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "10 Hz", "svr_demo_sensors", "svr topic tools",
       kDone, "synthetic 16-beam lidar (x y z intensity ring time)"},
      {kRealLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "20 Hz", "sensor gateway",
       "colocation, virtual world, recorder", kDone, "real lidar scan with per-point ring and time", kInSimRun},
      {kRealImu, "sensor_msgs/msg/Imu", QosClass::kSensor, "200 Hz", "sensor gateway", "colocation, recorder", kDone,
       "real IMU", kInSimRun},
      {kRealCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "15-30 Hz", "sensor gateway",
       "synthesis, policy, virtual world, recorder", kDone, "real camera image", kInSimRun},
      {kRealCameraInfo, "sensor_msgs/msg/CameraInfo", QosClass::kStatic, "on change", "sensor gateway",
       "synthesis, virtual world", kDone, "real camera intrinsics", kInSimRun},
      {kRealWheelOdom, "nav_msgs/msg/Odometry", QosClass::kSensor, "50 Hz", "sensor gateway",
       "colocation, policy, recorder", kDone, "wheel odometry: speed and yaw rate, dead-reckoned pose", kInSimRun},
      {kSimGroundTruthOdom, "nav_msgs/msg/Odometry", QosClass::kSensor, "IMU rate", "sensor gateway (sim source)",
       "evaluation, passthrough colocation", kDone, "true pose of the robot in the physical world frame", kInSimRun},
      {kSimVirtualFromReal, "geometry_msgs/msg/TransformStamped", QosClass::kStatic, "once",
       "sensor gateway (sim source)", "evaluation", kDone, "true X_virtual_physical of the physical stand-in",
       kInSimRun},
      {kDriveCommand, "svr_msgs/msg/DriveCommand", QosClass::kState, "20-50 Hz", "policy (expert, learned, human)",
       "sensor gateway, recorder", kDone, "steer, throttle, brake, high-level command, source", kInSimRun},
      {kDriveMode, "svr_msgs/msg/DriveMode", QosClass::kStatic, "on change", "operator, launcher", "sensor gateway",
       kDone, "which automatic driver may drive (the human always wins)"},
      {kEmergencyStop, "svr_msgs/msg/EmergencyStop", QosClass::kStatic, "on change", "operator, safety monitors",
       "sensor gateway", kDone, "latches a stop until explicitly cleared"},
      {kDriveStatus, "svr_msgs/msg/DriveStatus", QosClass::kState, "50 Hz", "sensor gateway", "monitoring, recorder",
       kDone, "applied command, source in control, watchdog and e-stop state", kInSimRun},
      {kRouteCommand, "svr_msgs/msg/RouteCommand", QosClass::kState, "10 Hz", "policy (route planner)",
       "policy, recorder", kDone, "high-level command (follow, left, right, straight) ahead of junctions",
       kInSimRun},
      {kRealOdom, "nav_msgs/msg/Odometry", QosClass::kState, "IMU rate", "colocation", "policy, recorder", kDone,
       "real pose in the real odometry frame (propagated; corrected at each scan)", kInSimRun},
      {kVirtualOdom, "nav_msgs/msg/Odometry", QosClass::kState, "IMU rate",
       "colocation (or the virtual world's passthrough)", "virtual world, policy, recorder", kDone,
       "the twin's pose in the virtual world frame", kInSimRun},
      {kColocationStatus, "svr_msgs/msg/ColocationStatus", QosClass::kState, "scan rate", "colocation",
       "monitoring, recorder", kDone, "filter state, effective points, VR matching error, latency, drops", kInSimRun},
      {kVirtualFromReal, "geometry_msgs/msg/TransformStamped", QosClass::kState, "scan rate", "colocation",
       "synthesis, recorder", kDone, "the estimated virtual<-real transform X_virtual_odom", kInSimRun},
      {kTf, "tf2_msgs/msg/TFMessage", QosClass::kSensor, "scan rate", "colocation", "ROS 2 tools", kDone,
       "virtual_world -> odom -> base_link for rviz2 and friends", kInSimRun},
      {kVirtualLidar, "sensor_msgs/msg/PointCloud2", QosClass::kSensor, "real lidar rate", "virtual world",
       "colocation, recorder", kDone, "noise-free virtual lidar at the twin's pose, real scan's stamp", kInSimRun},
      {kVirtualLidarPose, "geometry_msgs/msg/PoseStamped", QosClass::kSensor, "real lidar rate", "virtual world",
       "colocation", kDone, "the twin pose each virtual scan was rendered at (same stamp)", kInSimRun},
      {kVirtualCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "real camera rate", "virtual world",
       "synthesis, recorder", kDone, "virtual camera RGB at the twin's pose, real frame's stamp; the real camera's intrinsics with a 32 px overscan "
       "margin on every side (its camera_info says so)", kInSimRun},
      {kVirtualCameraDepth, "sensor_msgs/msg/Image", QosClass::kSensor, "real camera rate", "virtual world",
       "synthesis", kDone, "virtual depth along the optical axis (32FC1, m)", kInSimRun},
      {kVirtualCameraInstances, "sensor_msgs/msg/Image", QosClass::kSensor, "real camera rate", "virtual world",
       "synthesis, recorder", kDone, "instance id per pixel (16UC1)", kInSimRun},
      {kVirtualCameraPose, "geometry_msgs/msg/PoseStamped", QosClass::kSensor, "real camera rate", "virtual world",
       "synthesis", kDone, "the twin pose each virtual frame was rendered at (same stamp)", kInSimRun},
      {kVirtualCameraInfo, "sensor_msgs/msg/CameraInfo", QosClass::kStatic, "on change", "virtual world",
       "synthesis", kDone, "virtual camera intrinsics", kInSimRun},
      {kVirtualObstacles, "svr_msgs/msg/ObstacleArray", QosClass::kState, "tick rate", "virtual world",
       "policy (expert), synthesis, recorder", kDone, "virtual agents: pose, box, velocity, id, TTC", kInSimRun},
      {kVirtualTrafficLights, "svr_msgs/msg/TrafficLightArray", QosClass::kState, "tick rate", "virtual world",
       "policy (expert), recorder", kDone, "state of every traffic light", kInSimRun},
      {kVirtualCollisions, "svr_msgs/msg/CollisionEvent", QosClass::kState, "on contact", "virtual world",
       "launcher, recorder", kDone, "contact between the ego twin and a virtual agent, with TTC before it",
       kInSimRun},
      {kScenarioState, "svr_msgs/msg/ScenarioState", QosClass::kState, "tick rate", "virtual world",
       "launcher, recorder", kDone, "phase, fired events, collisions, road exits, outcome", kInSimRun},
      {kVirtualStaticMap, "sensor_msgs/msg/PointCloud2", QosClass::kStatic, "once", "virtual world", "colocation",
       kDone, "points on the twin's static surfaces, for late joiners", kInSimRun},
      {kArCameraImage, "sensor_msgs/msg/Image", QosClass::kSensor, "camera rate", "synthesis", "policy, recorder",
       kDone, "real image with virtual objects composited (rgb8, real frame's header)"},
      {kSynthesisReport, "svr_msgs/msg/SynthesisReport", QosClass::kState, "camera rate", "synthesis",
       "monitoring, recorder", kDone,
       "per AR frame: matcher, matches, inliers, transform and its source, overscan, per-object warps (depth warp), "
       "stage times, pairing counters"},
  };
  return kTopics;
}

const TopicSpec& FindTopic(const std::string& name) {
  for (const TopicSpec& topic : KnownTopics()) {
    if (name == topic.name) return topic;
  }
  throw std::out_of_range("topic " + name + " is not in svr::dds::KnownTopics() (common/dds/src/topics.cpp)");
}

TopicQos QosOf(const std::string& name) {
  switch (FindTopic(name).qos_class) {
    case QosClass::kSensor:
      return TopicQos::Sensor();
    case QosClass::kState:
      return TopicQos::State();
    case QosClass::kStatic:
      return TopicQos::Static();
  }
  throw std::logic_error("unhandled QoS class");
}

std::string RenderTopicTable() {
  std::ostringstream out;
  out << "| topic | type | QoS class | nominal rate | producer | consumers | status | in a sim run | description |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  for (const TopicSpec& topic : KnownTopics()) {
    TopicQos qos;
    qos.qos_class = topic.qos_class;
    out << "| `" << topic.name << "` | `" << topic.ros_type << "` | " << qos.ClassName() << " | " << topic.nominal_rate
        << " | " << topic.producer << " | " << topic.consumers << " | " << topic.status << " | " << (topic.in_sim_run ? "yes" : "no") << " | " << topic.description
        << " |\n";
  }
  return out.str();
}

}  // namespace svr::dds
