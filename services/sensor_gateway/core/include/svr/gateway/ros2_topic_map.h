#pragma once

// The gateway's `ros2` source: a real robot's ROS 2 driver publishes its sensors on its own
// topic names; the gateway relays them to SVR's /svr/real/... names and turns the arbiter's
// output into the driver's /cmd_vel. This header is the DDS-free part: the name map with
// its validation, and the command conversion.
//
// Defaults are an AgileX LIMO's drivers (limo_base, the lidar and Orbbec camera drivers).
// The LIMO's 2-D lidar publishes sensor_msgs/LaserScan on /scan; LaserScan is not among SVR's
// IDL types, so only a point-cloud topic (sensor_msgs/PointCloud2, default /points, e.g. from
// a 3-D lidar or a laser-to-cloud converter on the robot) is relayed.

#include <string>
#include <vector>

#include "svr/base/config.h"
#include "svr/vehicle/bicycle.h"

namespace svr::gateway {

/// One relayed topic: `from` on the robot, `to` in SVR (or the reverse for commands).
struct TopicRoute {
  std::string from;
  std::string to;
  std::string type;  ///< ROS 2 type name, e.g. "sensor_msgs/msg/Imu"
};

struct Ros2TopicMap {
  // Robot driver topics (inputs).
  std::string lidar_points = "/points";                       ///< sensor_msgs/msg/PointCloud2
  std::string imu = "/imu";                                   ///< sensor_msgs/msg/Imu
  std::string camera_image = "/camera/color/image_raw";       ///< sensor_msgs/msg/Image
  std::string camera_info = "/camera/color/camera_info";      ///< sensor_msgs/msg/CameraInfo
  std::string odom = "/odom";                                 ///< nav_msgs/msg/Odometry
  // Robot driver topic (output).
  std::string cmd_vel = "/cmd_vel";                           ///< geometry_msgs/msg/Twist

  // SVR topics (see docs/topics.md).
  std::string svr_lidar_points = "/svr/real/lidar/points";
  std::string svr_imu = "/svr/real/imu";
  std::string svr_camera_image = "/svr/real/camera/image";
  std::string svr_camera_info = "/svr/real/camera/camera_info";
  std::string svr_odom = "/svr/real/wheel_odom";

  /// The five sensor relays, robot -> SVR.
  std::vector<TopicRoute> SensorRoutes() const;

  /// Every name must be a valid absolute ROS 2 topic name (IsValidTopicName), the SVR names
  /// must be under /svr/, and no two inputs or outputs may share a name (a relay onto its own
  /// input would loop).
  /// @throws svr::ConfigError naming the field, the name and the rule it breaks.
  void Validate() const;

  /// Reads the robot-side names (lidar_points, imu, camera_image, camera_info, odom, cmd_vel)
  /// and the SVR-side ones (svr_lidar_points, ...) from `node`, defaults for absent keys,
  /// then Validate().
  /// @throws svr::ConfigError naming file, key and line.
  static Ros2TopicMap FromConfig(const ConfigNode& node);
};

/// Whether `name` is a valid fully qualified ROS 2 topic name: starts with '/', tokens of
/// [A-Za-z0-9_] separated by single '/', no token starting with a digit, no trailing '/',
/// no '__' (ROS 2 reserves it), at most 255 characters (DDS adds "rt"). Substitutions
/// ('~', '{}') and relative names are not accepted: the gateway has no namespace to expand
/// them in. On failure `why` (if not null) says which rule failed.
bool IsValidTopicName(const std::string& name, std::string* why = nullptr);

/// A geometry_msgs/Twist for a velocity-controlled car-like base.
struct TwistCommand {
  double linear_x_m_s = 0;    ///< forward speed, m/s (negative reversing)
  double angular_z_rad_s = 0;  ///< yaw rate, rad/s (positive turning left)
};

/// The /cmd_vel that makes a velocity-controlled robot (the LIMO's limo_base in Ackermann
/// mode) do what `command` would do to the simulated vehicle:
///
///   v     = BicycleModel(params).Step({speed = current_speed}, command, horizon_s).speed
///           (the speed the bicycle model reaches after horizon_s under this throttle/brake,
///            with its acceleration limits and resistance: throttle and brake are
///            accelerations, cmd_vel is a velocity, so the conversion integrates one step)
///   delta = command.steer * params.max_steer_rad   (the commanded bicycle steer angle)
///   angular_z = v tan(delta) / L                   (LIMO Ackermann convention, L wheelbase)
///
/// The LIMO driver inverts angular_z = v tan(delta) / L to a steering angle, so the robot
/// steers to delta whatever the speed, except at v = 0: a stopped Ackermann robot cannot
/// be told a steering angle through a Twist (angular_z is 0).
/// @param current_speed_m_s measured speed (wheel odometry), m/s.
/// @param horizon_s the command period, (0, 1] s.
/// @throws std::invalid_argument for a non-finite input or horizon out of range, or
///         invalid params.
TwistCommand TwistFromCommand(const vehicle::ActuatorCommand& command, double current_speed_m_s,
                              const vehicle::VehicleParams& params, double horizon_s);

/// An ackermann_msgs/AckermannDrive for a base that takes a steering angle and a speed.
struct AckermannCommand {
  double steering_angle_rad = 0;  ///< positive turning left
  double speed_m_s = 0;           ///< forward speed, m/s
};

/// The AckermannDrive that does what `command` would: steering_angle = command.steer *
/// params.max_steer_rad (not clamped: the arbiter's output is in [-1, 1]) and the speed of
/// @p twist, TwistFromCommand's for the same command.
AckermannCommand AckermannFromCommand(const vehicle::ActuatorCommand& command, const TwistCommand& twist,
                                      const vehicle::VehicleParams& params);

}  // namespace svr::gateway
