#pragma once

// The virtual world publishes each virtual scan twice over: the cloud (in the virtual lidar
// frame) and the base pose it was rendered at, on two topics with the same stamp. Either may
// come first; VirtualScanPairer keeps the recent ones of each by stamp and hands out a scan
// when both halves of one stamp are there. No DDS.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "svr/colocation/colocation.h"
#include "svr/geometry/lidar_point.h"

namespace svr::colocation {

/// A virtual scan whose cloud and pose have met.
struct VirtualScan {
  std::int64_t stamp_ns = 0;
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();  ///< the pose it was rendered at
  std::vector<LidarPoint> points;  ///< as measured, in the virtual lidar frame
};

class VirtualScanPairer {
 public:
  /// Poses kept by stamp. A pose stays after its cloud came: it is small, and a cloud of its
  /// stamp that comes again pairs with it again.
  static constexpr std::size_t kPosesKept = 50;
  /// Clouds kept by stamp until their pose comes; fewer than poses, as a cloud is large.
  static constexpr std::size_t kCloudsKept = 5;

  /// Keeps @p X_virtual_base for @p stamp_ns (replacing one of the same stamp), forgets the
  /// oldest stamps beyond kPosesKept, then returns the scan of @p stamp_ns if its cloud is
  /// here (the cloud is handed out and forgotten; the pose is kept).
  std::optional<VirtualScan> AddPose(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_base);
  /// Keeps @p points for @p stamp_ns (replacing a cloud of the same stamp), forgets the oldest
  /// stamps beyond kCloudsKept, then returns the scan of @p stamp_ns if its pose is here.
  std::optional<VirtualScan> AddCloud(std::int64_t stamp_ns, std::vector<LidarPoint> points);

  std::size_t poses_waiting() const { return poses_.size(); }
  std::size_t clouds_waiting() const { return clouds_.size(); }

 private:
  std::optional<VirtualScan> TakeScan(std::int64_t stamp_ns);

  std::map<std::int64_t, Eigen::Isometry3d> poses_;
  std::map<std::int64_t, std::vector<LidarPoint>> clouds_;
};

/// X_virtual_lidar of a virtual scan rendered at @p X_virtual_base: the virtual lidar is
/// mounted as the real one, X_virtual_base * X_base_imu * X_imu_lidar of @p config.
Eigen::Isometry3d VirtualLidarPose(const ColocationConfig& config, const Eigen::Isometry3d& X_virtual_base);

}  // namespace svr::colocation
