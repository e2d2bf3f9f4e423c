#include "svr/gateway/ros2_topic_map.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <stdexcept>

namespace svr::gateway {
namespace {

constexpr std::size_t kMaxTopicNameLength = 255;

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

}  // namespace

bool IsValidTopicName(const std::string& name, std::string* why) {
  if (name.empty()) return Fail(why, "is empty");
  if (name.size() > kMaxTopicNameLength) return Fail(why, "is longer than 255 characters");
  if (name.front() != '/') return Fail(why, "must be absolute (start with '/')");
  if (name.size() > 1 && name.back() == '/') return Fail(why, "must not end with '/'");
  if (name == "/") return Fail(why, "has no name after '/'");
  if (name.find("//") != std::string::npos) return Fail(why, "must not contain '//'");
  if (name.find("__") != std::string::npos) return Fail(why, "must not contain '__' (reserved by ROS 2)");
  bool token_start = true;
  for (std::size_t i = 1; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '/') {
      token_start = true;
      continue;
    }
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      return Fail(why, std::string("has the character '") + c + "' (only A-Z a-z 0-9 _ and / are allowed)");
    }
    if (token_start && std::isdigit(static_cast<unsigned char>(c))) {
      return Fail(why, "has a name component starting with a digit");
    }
    token_start = false;
  }
  return true;
}

std::vector<TopicRoute> Ros2TopicMap::SensorRoutes() const {
  return {
      {lidar_points, svr_lidar_points, "sensor_msgs/msg/PointCloud2"},
      {imu, svr_imu, "sensor_msgs/msg/Imu"},
      {camera_image, svr_camera_image, "sensor_msgs/msg/Image"},
      {camera_info, svr_camera_info, "sensor_msgs/msg/CameraInfo"},
      {odom, svr_odom, "nav_msgs/msg/Odometry"},
  };
}

void Ros2TopicMap::Validate() const {
  const std::pair<const char*, const std::string*> fields[] = {
      {"lidar_points", &lidar_points},   {"imu", &imu},
      {"camera_image", &camera_image},   {"camera_info", &camera_info},
      {"odom", &odom},                   {"cmd_vel", &cmd_vel},
      {"svr_lidar_points", &svr_lidar_points}, {"svr_imu", &svr_imu},
      {"svr_camera_image", &svr_camera_image}, {"svr_camera_info", &svr_camera_info},
      {"svr_odom", &svr_odom},
  };
  std::map<std::string, std::string> used;  // name -> field
  for (const auto& [field, name] : fields) {
    std::string why;
    if (!IsValidTopicName(*name, &why)) {
      throw ConfigError(std::string("Ros2TopicMap.") + field + ": topic name '" + *name + "' " + why);
    }
    if (std::string(field).rfind("svr_", 0) == 0 && name->rfind("/svr/", 0) != 0) {
      throw ConfigError(std::string("Ros2TopicMap.") + field + ": SVR topic '" + *name + "' must be under /svr/");
    }
    const auto [it, inserted] = used.emplace(*name, field);
    if (!inserted) {
      throw ConfigError(std::string("Ros2TopicMap.") + field + ": topic '" + *name + "' is already used by " +
                        it->second);
    }
  }
}

Ros2TopicMap Ros2TopicMap::FromConfig(const ConfigNode& node) {
  Ros2TopicMap m;
  const std::pair<const char*, std::string*> fields[] = {
      {"lidar_points", &m.lidar_points},   {"imu", &m.imu},
      {"camera_image", &m.camera_image},   {"camera_info", &m.camera_info},
      {"odom", &m.odom},                   {"cmd_vel", &m.cmd_vel},
      {"svr_lidar_points", &m.svr_lidar_points}, {"svr_imu", &m.svr_imu},
      {"svr_camera_image", &m.svr_camera_image}, {"svr_camera_info", &m.svr_camera_info},
      {"svr_odom", &m.svr_odom},
  };
  for (const auto& [key, value] : fields) {
    *value = node.Get<std::string>(key, *value);
    std::string why;
    if (!IsValidTopicName(*value, &why)) throw node.Error(key, "topic name '" + *value + "' " + why);
  }
  try {
    m.Validate();
  } catch (const ConfigError& error) {
    throw node.Error("", error.what());
  }
  return m;
}

TwistCommand TwistFromCommand(const vehicle::ActuatorCommand& command, double current_speed_m_s,
                              const vehicle::VehicleParams& params, double horizon_s) {
  if (!std::isfinite(current_speed_m_s)) {
    throw std::invalid_argument("TwistFromCommand: current_speed_m_s must be finite (got " +
                                std::to_string(current_speed_m_s) + ")");
  }
  if (!(std::isfinite(horizon_s) && horizon_s > 0 && horizon_s <= 1)) {
    throw std::invalid_argument("TwistFromCommand: horizon_s must be in (0, 1] s (got " + std::to_string(horizon_s) + ")");
  }
  const vehicle::BicycleModel model(params);  // validates params
  vehicle::VehicleState state;
  state.speed = current_speed_m_s;
  // Step validates the command (NaN throws) and clamps out-of-range fields and speeds.
  const vehicle::VehicleState next = model.Step(state, command, horizon_s);
  const double delta = std::clamp(command.steer, -1.0, 1.0) * params.max_steer_rad;
  TwistCommand twist;
  twist.linear_x_m_s = next.speed;
  twist.angular_z_rad_s = next.speed * std::tan(delta) / params.wheelbase_m;
  return twist;
}

AckermannCommand AckermannFromCommand(const vehicle::ActuatorCommand& command, const TwistCommand& twist,
                                      const vehicle::VehicleParams& params) {
  return {command.steer * params.max_steer_rad, twist.linear_x_m_s};
}

}  // namespace svr::gateway
