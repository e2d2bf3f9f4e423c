// The GICP/NDT map-alignment baseline: it finds a known offset between a scan and the map it
// was cut from, refuses what it cannot align, and checks its configuration.

#include "svr/colocation/map_alignment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace svr::colocation {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// A corner of a room: floor and two walls (4 m x 4 m x 2 m), 5 cm grid, in V.
std::vector<Eigen::Vector3d> RoomCorner() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= 80; ++i) {
    for (int j = 0; j <= 80; ++j) points.emplace_back(0.05 * i, 0.05 * j, 0.0);
    for (int k = 0; k <= 40; ++k) {
      points.emplace_back(0.05 * i, 0.0, 0.05 * k);
      points.emplace_back(0.0, 0.05 * i, 0.05 * k);
    }
  }
  return points;
}

Eigen::Isometry3d Planar(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, 0;
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

class MapAlignmentRecovers : public ::testing::TestWithParam<const char*> {};

// The scan is the map seen through X_virtual_odom_true^-1; from a guess 10 cm and 2 degrees
// off, the registration must come back within 2 cm and 0.5 degrees of the truth.
TEST_P(MapAlignmentRecovers, AKnownOffsetFromAWrongGuess) {
  MapAlignmentConfig config;
  config.method = GetParam();
  MapAlignment alignment(config);
  const std::vector<Eigen::Vector3d> map = RoomCorner();
  alignment.SetTarget(map);
  ASSERT_TRUE(alignment.has_target());
  const Eigen::Isometry3d X_virtual_odom_true = Planar(0.3, -0.2, 3.0 * M_PI / 180);
  std::vector<Eigen::Vector3d> scan_odom;
  for (std::size_t i = 0; i < map.size(); i += 3) scan_odom.push_back(X_virtual_odom_true.inverse() * map[i]);
  const Eigen::Isometry3d guess = Planar(0.3 + 0.1, -0.2, 5.0 * M_PI / 180);
  const MapAlignmentResult result = alignment.Align(scan_odom, guess);
  ASSERT_TRUE(result.accepted) << GetParam() << " fitness " << result.fitness_m2;
  EXPECT_LT((result.X_virtual_odom.translation() - X_virtual_odom_true.translation()).norm(), 0.02);
  const Eigen::AngleAxisd error(result.X_virtual_odom.linear().transpose() * X_virtual_odom_true.linear());
  EXPECT_LT(std::abs(error.angle()), 0.5 * M_PI / 180);
  EXPECT_LT(result.fitness_m2, config.max_fitness_m2);
}

INSTANTIATE_TEST_SUITE_P(Methods, MapAlignmentRecovers, ::testing::Values("gicp", "ndt"));

TEST(MapAlignment, RefusesAScanThatDoesNotFitTheMap) {
  MapAlignmentConfig config;
  config.method = "gicp";
  config.max_fitness_m2 = 1e-4;
  MapAlignment alignment(config);
  alignment.SetTarget(RoomCorner());
  // A ball of points 3 m above the room: nothing of the map is near it.
  std::vector<Eigen::Vector3d> scan;
  for (int i = 0; i < 400; ++i) {
    const double a = 0.1 * i;
    const double b = 0.037 * i;
    scan.emplace_back(2 + 0.5 * std::cos(a) * std::sin(b), 2 + 0.5 * std::sin(a) * std::sin(b), 5 + 0.5 * std::cos(b));
  }
  EXPECT_FALSE(alignment.Align(scan, Eigen::Isometry3d::Identity()).accepted);
}

TEST(MapAlignment, AlignWithoutATargetIsALogicError) {
  MapAlignmentConfig config;
  config.method = "ndt";
  const MapAlignment alignment(config);
  EXPECT_FALSE(alignment.has_target());
  EXPECT_THROW(alignment.Align({Eigen::Vector3d::Zero()}, Eigen::Isometry3d::Identity()), std::logic_error);
}

TEST(MapAlignmentConfig, RejectsBadValuesAndTheNoneMethod) {
  MapAlignmentConfig config;
  EXPECT_FALSE(config.enabled());
  EXPECT_THROW(MapAlignment{config}, std::invalid_argument);
  config.method = "icp";
  EXPECT_THROW(config.Validate(), std::invalid_argument);
  config.method = "gicp";
  config.rate_hz = 0;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("rate_hz must be > 0 (got 0")));
}

}  // namespace
}  // namespace svr::colocation
