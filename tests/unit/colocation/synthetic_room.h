#pragma once

// Synthetic surfaces for the colocation tests: a walled room with a few boxes, sampled as
// points, and helpers to see it from a pose.

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::colocation::testing {

inline Eigen::Isometry3d PlanarPose(double x, double y, double yaw, double z = 0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

/// Points every `spacing` m on the floor (z = 0) of a 6 x 5 m room, its four 1 m walls and
/// two boxes, in the room's frame.
inline std::vector<Eigen::Vector3d> RoomPoints(double spacing = 0.05) {
  std::vector<Eigen::Vector3d> points;
  const double x0 = -3, x1 = 3, y0 = -2.5, y1 = 2.5, h = 1.0;
  for (double x = x0; x <= x1 + 1e-9; x += spacing) {
    for (double y = y0; y <= y1 + 1e-9; y += spacing) points.emplace_back(x, y, 0);
  }
  for (double z = spacing; z <= h + 1e-9; z += spacing) {
    for (double x = x0; x <= x1 + 1e-9; x += spacing) {
      points.emplace_back(x, y0, z);
      points.emplace_back(x, y1, z);
    }
    for (double y = y0; y <= y1 + 1e-9; y += spacing) {
      points.emplace_back(x0, y, z);
      points.emplace_back(x1, y, z);
    }
  }
  // Two boxes, 0.4 x 0.6 x 0.5 m, sides only (their faces break the room's symmetry).
  for (const Eigen::Vector2d& c : {Eigen::Vector2d(1.2, 1.0), Eigen::Vector2d(-1.5, -0.8)}) {
    for (double z = spacing; z <= 0.5 + 1e-9; z += spacing) {
      for (double s = -0.2; s <= 0.2 + 1e-9; s += spacing) {
        points.emplace_back(c.x() + s, c.y() - 0.3, z);
        points.emplace_back(c.x() + s, c.y() + 0.3, z);
      }
      for (double s = -0.3; s <= 0.3 + 1e-9; s += spacing) {
        points.emplace_back(c.x() - 0.2, c.y() + s, z);
        points.emplace_back(c.x() + 0.2, c.y() + s, z);
      }
    }
  }
  return points;
}

/// Every `stride`-th point of `world` within `range` of the pose, expressed in its frame.
inline std::vector<Eigen::Vector3d> SeenFrom(const Eigen::Isometry3d& X_world_sensor,
                                             const std::vector<Eigen::Vector3d>& world, double range, int stride) {
  std::vector<Eigen::Vector3d> seen;
  const Eigen::Isometry3d X_sensor_world = X_world_sensor.inverse();
  for (std::size_t i = 0; i < world.size(); i += static_cast<std::size_t>(stride)) {
    if ((world[i] - X_world_sensor.translation()).norm() <= range) seen.push_back(X_sensor_world * world[i]);
  }
  return seen;
}

}  // namespace svr::colocation::testing
