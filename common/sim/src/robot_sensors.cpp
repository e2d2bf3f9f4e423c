#include "svr/sim/robot_sensors.h"

#include <cmath>

namespace svr::sim {

LidarConfig RobotLidar() {
  LidarConfig config = LidarConfig::Spinning16();
  config.rate_hz = 20;
  config.min_range_m = 0.15;
  config.X_base_lidar.translation() = Eigen::Vector3d(0.05, 0, 0.2);
  return config;
}

CameraConfig RobotCamera() {
  constexpr double kHalfFieldOfViewRad = 35.0 * M_PI / 180.0;
  CameraConfig config;
  config.width = 320;
  config.height = 240;
  config.fx = config.fy = (config.width / 2.0) / std::tan(kHalfFieldOfViewRad);
  config.cx = (config.width - 1) / 2.0;
  config.cy = (config.height - 1) / 2.0;
  config.X_base_camera = CameraMountLookingForward(Eigen::Vector3d(0.12, 0, 0.16), 0.15);
  return config;
}

}  // namespace svr::sim
