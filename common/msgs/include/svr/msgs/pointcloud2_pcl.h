#pragma once

#include <cstdint>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include "sensor_msgs/msg/PointCloud2.h"
#include "std_msgs/msg/Header.h"

namespace svr::msgs {

/// A lidar point with intensity, ring (beam index) and time (s relative to the cloud's
/// stamp), the point type of LIO front ends (same field names as the velodyne driver).
struct EIGEN_ALIGN16 PointXYZIRT {
  PCL_ADD_POINT4D;  // x, y, z (m) and the padding PCL's SSE code expects
  float intensity = 0;
  std::uint16_t ring = 0;
  float time = 0;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

/// The points of `cloud` as read by FromPointCloud2 (any layout; non-finite points dropped,
/// so the result is dense, height 1). Attributes the cloud lacks are 0. The PCL header
/// gets the frame_id and the stamp in microseconds (pcl_conversions' convention).
/// @throws ConversionError as FromPointCloud2, or for an invalid header stamp.
pcl::PointCloud<PointXYZIRT> ToPcl(const sensor_msgs::msg::PointCloud2& cloud);

/// As ToPcl, keeping x, y, z and intensity.
pcl::PointCloud<pcl::PointXYZI> ToPclXYZI(const sensor_msgs::msg::PointCloud2& cloud);

/// `cloud` in ToPointCloud2's layout with `header` (the PCL header is not used).
/// @throws ConversionError as ToPointCloud2.
sensor_msgs::msg::PointCloud2 FromPcl(const pcl::PointCloud<PointXYZIRT>& cloud,
                                      const std_msgs::msg::Header& header);

/// As above; ring and time are written as 0, since PointXYZI has neither.
sensor_msgs::msg::PointCloud2 FromPcl(const pcl::PointCloud<pcl::PointXYZI>& cloud,
                                      const std_msgs::msg::Header& header);

}  // namespace svr::msgs

POINT_CLOUD_REGISTER_POINT_STRUCT(svr::msgs::PointXYZIRT,
                                  (float, x, x)(float, y, y)(float, z, z)
                                  (float, intensity, intensity)
                                  (std::uint16_t, ring, ring)
                                  (float, time, time))
