#include "svr/colocation/virtual_scan_pairer.h"

#include <utility>

namespace svr::colocation {

namespace {

template <typename Value>
void ForgetOldestBeyond(std::map<std::int64_t, Value>& by_stamp, std::size_t kept) {
  while (by_stamp.size() > kept) by_stamp.erase(by_stamp.begin());
}

}  // namespace

std::optional<VirtualScan> VirtualScanPairer::AddPose(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_base) {
  poses_[stamp_ns] = X_virtual_base;
  ForgetOldestBeyond(poses_, kPosesKept);
  return TakeScan(stamp_ns);
}

std::optional<VirtualScan> VirtualScanPairer::AddCloud(std::int64_t stamp_ns, std::vector<LidarPoint> points) {
  clouds_[stamp_ns] = std::move(points);
  ForgetOldestBeyond(clouds_, kCloudsKept);
  return TakeScan(stamp_ns);
}

std::optional<VirtualScan> VirtualScanPairer::TakeScan(std::int64_t stamp_ns) {
  const auto pose = poses_.find(stamp_ns);
  const auto cloud = clouds_.find(stamp_ns);
  if (pose == poses_.end() || cloud == clouds_.end()) return std::nullopt;
  VirtualScan scan;
  scan.stamp_ns = stamp_ns;
  scan.X_virtual_base = pose->second;
  scan.points = std::move(cloud->second);
  clouds_.erase(cloud);
  return scan;
}

Eigen::Isometry3d VirtualLidarPose(const ColocationConfig& config, const Eigen::Isometry3d& X_virtual_base) {
  return X_virtual_base * config.X_base_imu * config.X_imu_lidar;
}

}  // namespace svr::colocation
