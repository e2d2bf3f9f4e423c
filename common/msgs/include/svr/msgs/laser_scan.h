#pragma once

#include <cstddef>

#include "sensor_msgs/msg/LaserScan.h"
#include "svr/msgs/pointcloud2.h"

namespace svr::msgs {

/// The returns of a planar scan (sensor_msgs/LaserScan, e.g. a LIMO's /scan) as lidar points
/// in the scan's frame: ray i at angle angle_min + i * angle_increment, z = 0, ring 0,
/// time_offset_s = i * time_increment, intensity from `intensities` when present.
struct PlanarScanPoints {
  LidarScan scan;                    ///< has_ring false; has_time true when time_increment != 0
  std::size_t skipped_no_return = 0;  ///< rays outside [range_min, range_max] or not finite
};

/// Converts every valid ray. A ray without a return (range NaN, inf, or outside
/// [range_min, range_max], as REP 117 says drivers report it) is skipped and counted.
/// @throws ConversionError if angle_increment is zero or not finite, angle_min, range_min,
///   range_max or time_increment is not finite, range_max < range_min, or `intensities` is
///   neither empty nor as long as `ranges`.
PlanarScanPoints FromLaserScan(const sensor_msgs::msg::LaserScan& scan);

}  // namespace svr::msgs
