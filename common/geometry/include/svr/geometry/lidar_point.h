#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace svr {

/// One lidar return in the sensor frame (p_lidar_point), as drivers and simulators produce it.
struct LidarPoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // m
  float intensity = 0;                                 // driver units (simulated: [0, 255])
  std::uint16_t ring = 0;                              // laser (beam) index
  float time_offset_s = 0;                             // s, relative to the scan's stamp
};

}  // namespace svr
