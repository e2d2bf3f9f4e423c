// VirtualScanPairer: a virtual cloud and the pose it was rendered at meet by stamp in either
// order; only the recent ones of each are kept; the virtual lidar's pose from the base's.

#include <gtest/gtest.h>

#include <vector>

#include <Eigen/Geometry>

#include "svr/colocation/virtual_scan_pairer.h"

namespace svr::colocation {
namespace {

Eigen::Isometry3d At(double x) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().x() = x;
  return X;
}

std::vector<LidarPoint> Cloud(float x) {
  LidarPoint point;
  point.position.x() = x;
  return {point};
}

TEST(VirtualScanPairer, PairsACloudWithItsPoseWhicheverComesFirst) {
  VirtualScanPairer pairer;
  EXPECT_FALSE(pairer.AddPose(100, At(1.0)).has_value());
  const std::optional<VirtualScan> scan = pairer.AddCloud(100, Cloud(2.0F));
  ASSERT_TRUE(scan.has_value());
  EXPECT_EQ(scan->stamp_ns, 100);
  EXPECT_DOUBLE_EQ(scan->X_virtual_base.translation().x(), 1.0);
  ASSERT_EQ(scan->points.size(), 1U);
  EXPECT_FLOAT_EQ(scan->points[0].position.x(), 2.0F);

  EXPECT_FALSE(pairer.AddCloud(200, Cloud(3.0F)).has_value());
  const std::optional<VirtualScan> later = pairer.AddPose(200, At(4.0));
  ASSERT_TRUE(later.has_value());
  EXPECT_FLOAT_EQ(later->points[0].position.x(), 3.0F);
}

TEST(VirtualScanPairer, DoesNotPairDifferentStamps) {
  VirtualScanPairer pairer;
  pairer.AddPose(100, At(1.0));
  EXPECT_FALSE(pairer.AddCloud(101, Cloud(1.0F)).has_value());
  EXPECT_EQ(pairer.clouds_waiting(), 1U);
}

TEST(VirtualScanPairer, ForgetsThePairedCloudButKeepsThePose) {
  VirtualScanPairer pairer;
  pairer.AddPose(100, At(1.0));
  ASSERT_TRUE(pairer.AddCloud(100, Cloud(1.0F)).has_value());
  EXPECT_EQ(pairer.clouds_waiting(), 0U);
  EXPECT_EQ(pairer.poses_waiting(), 1U);
  // A cloud of that stamp sent again pairs with the same pose again.
  EXPECT_TRUE(pairer.AddCloud(100, Cloud(5.0F)).has_value());
}

TEST(VirtualScanPairer, KeepsOnlyTheNewestCloudsAndPoses) {
  VirtualScanPairer pairer;
  for (std::int64_t stamp = 1; stamp <= 7; ++stamp) pairer.AddCloud(stamp, Cloud(0.0F));
  EXPECT_EQ(pairer.clouds_waiting(), VirtualScanPairer::kCloudsKept);
  EXPECT_FALSE(pairer.AddPose(2, At(0.0)).has_value());  // stamps 1 and 2 were forgotten
  EXPECT_TRUE(pairer.AddPose(3, At(0.0)).has_value());
  // A cloud older than every kept one is forgotten as it comes, even with its pose here.
  VirtualScanPairer full;
  for (std::int64_t stamp = 10; stamp < 10 + static_cast<std::int64_t>(VirtualScanPairer::kCloudsKept); ++stamp) {
    full.AddCloud(stamp, Cloud(0.0F));
  }
  full.AddPose(5, At(0.0));
  EXPECT_FALSE(full.AddCloud(5, Cloud(0.0F)).has_value());

  VirtualScanPairer poses;
  for (std::int64_t stamp = 1; stamp <= static_cast<std::int64_t>(VirtualScanPairer::kPosesKept) + 1; ++stamp) {
    poses.AddPose(stamp, At(0.0));
  }
  EXPECT_EQ(poses.poses_waiting(), VirtualScanPairer::kPosesKept);
  EXPECT_FALSE(poses.AddCloud(1, Cloud(0.0F)).has_value());  // the oldest pose is gone
  EXPECT_TRUE(poses.AddCloud(2, Cloud(0.0F)).has_value());
}

TEST(VirtualLidarPose, MountsTheVirtualLidarAsTheRealOne) {
  ColocationConfig config;
  config.X_base_imu = At(0.1);
  config.X_imu_lidar.translation() = Eigen::Vector3d(0.05, 0, 0.2);
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();
  X_virtual_base.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_virtual_base.translation() = Eigen::Vector3d(3, 4, 0);
  // Base yawed 90 deg: the lidar's 0.15 m ahead of the base lies along virtual +y.
  const Eigen::Isometry3d X_virtual_lidar = VirtualLidarPose(config, X_virtual_base);
  EXPECT_TRUE(X_virtual_lidar.translation().isApprox(Eigen::Vector3d(3, 4.15, 0.2), 1e-12));
  EXPECT_TRUE(X_virtual_lidar.linear().isApprox(X_virtual_base.linear()));
}

}  // namespace
}  // namespace svr::colocation
