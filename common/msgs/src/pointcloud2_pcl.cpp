#include "svr/msgs/pointcloud2_pcl.h"

#include <vector>

#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"

namespace svr::msgs {
namespace {

// pcl_conversions' convention: PCL stamps are microseconds since the epoch.
pcl::PCLHeader ToPclHeader(const std_msgs::msg::Header& header) {
  pcl::PCLHeader pcl_header;
  pcl_header.stamp = static_cast<std::uint64_t>(ToNanoseconds(header.stamp()) / 1000);
  pcl_header.frame_id = header.frame_id();
  return pcl_header;
}

template <typename PointT, typename Convert>
pcl::PointCloud<PointT> ToPclCloud(const sensor_msgs::msg::PointCloud2& cloud, Convert&& convert) {
  const pcl::PCLHeader header = ToPclHeader(cloud.header());
  const LidarScan scan = FromPointCloud2(cloud);
  pcl::PointCloud<PointT> pcl_cloud;
  pcl_cloud.header = header;
  pcl_cloud.reserve(scan.points.size());
  for (const LidarPoint& point : scan.points) pcl_cloud.push_back(convert(point));
  pcl_cloud.width = static_cast<std::uint32_t>(pcl_cloud.size());
  pcl_cloud.height = 1;
  pcl_cloud.is_dense = true;  // FromPointCloud2 dropped the non-finite points
  return pcl_cloud;
}

}  // namespace

pcl::PointCloud<PointXYZIRT> ToPcl(const sensor_msgs::msg::PointCloud2& cloud) {
  return ToPclCloud<PointXYZIRT>(cloud, [](const LidarPoint& point) {
    PointXYZIRT pcl_point;
    pcl_point.getVector3fMap() = point.position;
    pcl_point.intensity = point.intensity;
    pcl_point.ring = point.ring;
    pcl_point.time = point.time_offset_s;
    return pcl_point;
  });
}

pcl::PointCloud<pcl::PointXYZI> ToPclXYZI(const sensor_msgs::msg::PointCloud2& cloud) {
  return ToPclCloud<pcl::PointXYZI>(cloud, [](const LidarPoint& point) {
    pcl::PointXYZI pcl_point;
    pcl_point.getVector3fMap() = point.position;
    pcl_point.intensity = point.intensity;
    return pcl_point;
  });
}

sensor_msgs::msg::PointCloud2 FromPcl(const pcl::PointCloud<PointXYZIRT>& cloud,
                                      const std_msgs::msg::Header& header) {
  std::vector<LidarPoint> points;
  points.reserve(cloud.size());
  for (const PointXYZIRT& pcl_point : cloud) {
    points.push_back({pcl_point.getVector3fMap(), pcl_point.intensity, pcl_point.ring,
                      pcl_point.time});
  }
  return ToPointCloud2(points, header);
}

sensor_msgs::msg::PointCloud2 FromPcl(const pcl::PointCloud<pcl::PointXYZI>& cloud,
                                      const std_msgs::msg::Header& header) {
  std::vector<LidarPoint> points;
  points.reserve(cloud.size());
  for (const pcl::PointXYZI& pcl_point : cloud) {
    points.push_back({pcl_point.getVector3fMap(), pcl_point.intensity, 0, 0.0f});
  }
  return ToPointCloud2(points, header);
}

}  // namespace svr::msgs
