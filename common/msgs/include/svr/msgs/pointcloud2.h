#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/geometry/lidar_point.h"
#include "std_msgs/msg/Header.h"

namespace svr::msgs {

/// One lidar return; defined in common/geometry so that cores need no message types.
using LidarPoint = svr::LidarPoint;

/// The points of a PointCloud2 and which optional attributes the cloud carried.
/// Attributes it did not carry are 0 in every point.
struct LidarScan {
  std::vector<LidarPoint> points;
  std::size_t skipped_non_finite = 0;  // points dropped for a non-finite value
  bool has_intensity = false;
  bool has_ring = false;
  bool has_time = false;
};

/// Reads a PointCloud2 of any field layout, by field name:
///   x, y, z    FLOAT32 or FLOAT64, required
///   intensity  FLOAT32, FLOAT64, UINT8 or UINT16, optional
///   ring       UINT8 or UINT16, optional
///   time       FLOAT32 or FLOAT64, s relative to the stamp (Velodyne, Hesai relative)
///   t          UINT32, ns relative to the stamp (Ouster)
///   timestamp  FLOAT64, absolute s since the epoch; converted to an offset from the stamp
/// The first time field present in that order (time, t, timestamp) is used.
/// Points are read row by row (an organized cloud comes out flattened); a point with a
/// non-finite x, y, z, intensity or time is skipped and counted. Big-endian clouds are
/// byte-swapped. Bytes beyond row_step * height are ignored.
/// @throws ConversionError if point_step == 0 while width > 0; a field has an unknown
///   datatype, a duplicate name, or ends beyond point_step (offset + size * count);
///   x, y or z is missing; a field above has count != 1 or an unlisted datatype;
///   row_step < width * point_step; data.size() < row_step * height; or, with a
///   `timestamp` field, the header stamp is invalid (see ToNanoseconds).
LidarScan FromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud);

/// Writes `points` in the layout of the ROS 2 velodyne driver (what LIO front ends expect):
///   x, y, z, intensity FLOAT32 at 0, 4, 8, 12; ring UINT16 at 16; time FLOAT32 at 18;
///   point_step 22, height 1, width points.size(), row_step width * 22, little-endian.
/// is_dense is true unless a point has a non-finite position, intensity or time.
/// @throws ConversionError if width * point_step does not fit in uint32.
sensor_msgs::msg::PointCloud2 ToPointCloud2(const std::vector<LidarPoint>& points,
                                            const std_msgs::msg::Header& header);

/// Only x, y, z of `cloud` (other fields are not read or checked beyond their extent,
/// datatype and name); points with a non-finite coordinate are skipped.
/// @throws ConversionError as FromPointCloud2 for the layout and x, y, z.
std::vector<Eigen::Vector3f> PositionsFromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud);

/// Writes x, y, z FLOAT32 at 0, 4, 8: point_step 12, height 1, little-endian;
/// is_dense is true unless a position is non-finite.
/// @throws ConversionError if width * point_step does not fit in uint32.
sensor_msgs::msg::PointCloud2 PositionsToPointCloud2(const std::vector<Eigen::Vector3f>& positions,
                                                     const std_msgs::msg::Header& header);

}  // namespace svr::msgs
