// The colocation pipeline on synthetic input: initialisation from a static interval, input
// checks (every bad input is dropped and counted, never fed to the filter), IMU gaps, scans
// without effective points, and tracking a room while standing and while driving.

#include "svr/colocation/colocation.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/base/config.h"
#include "synthetic_room.h"

namespace svr::colocation {
namespace {

using testing::PlanarPose;
using testing::RoomPoints;
using testing::SeenFrom;

constexpr double kG = 9.80665;
constexpr std::int64_t kImuPeriodNs = 5'000'000;  // 200 Hz

ImuReading AtRest(std::int64_t t_ns) { return {t_ns, Eigen::Vector3d(0, 0, kG), Eigen::Vector3d::Zero()}; }

std::vector<LidarPoint> ScanOf(const std::vector<Eigen::Vector3d>& points_lidar) {
  std::vector<LidarPoint> scan;
  for (const Eigen::Vector3d& p : points_lidar) {
    LidarPoint point;
    point.position = p.cast<float>();
    scan.push_back(point);
  }
  return scan;
}

// Feeds IMU at rest from `from` to `to` (inclusive).
void FeedRest(Colocation& colocation, std::int64_t from_ns, std::int64_t to_ns) {
  for (std::int64_t t = from_ns; t <= to_ns; t += kImuPeriodNs) colocation.AddImu(AtRest(t));
}

ColocationConfig RoomConfig() {
  ColocationConfig config;
  config.init_duration_s = 0.2;
  config.use_wheel_speed = false;
  return config;
}

TEST(Colocation, InitialisesFromAStaticIntervalWithGravityAndGyroBias) {
  ColocationConfig config = RoomConfig();
  Colocation colocation(config);
  const Eigen::Vector3d gyro_bias(0.002, -0.001, 0.003);
  // Tilted by 3 degrees about x: the support force is not along the IMU's z.
  const Eigen::Matrix3d R_tilt = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (std::int64_t t = 0; t < 150'000'000; t += kImuPeriodNs) {
    EXPECT_FALSE(colocation.AddImu({t, R_tilt.transpose() * Eigen::Vector3d(0, 0, kG), gyro_bias}).has_value());
  }
  EXPECT_EQ(colocation.status(), FilterStatus::kInitialising);
  std::optional<PoseOutput> pose;
  for (std::int64_t t = 150'000'000; t <= 300'000'000; t += kImuPeriodNs) {
    pose = colocation.AddImu({t, R_tilt.transpose() * Eigen::Vector3d(0, 0, kG), gyro_bias});
  }
  ASSERT_TRUE(pose.has_value());
  EXPECT_EQ(colocation.status(), FilterStatus::kLioOnly);  // no virtual map yet
  EXPECT_LT((colocation.filter().state().gyro_bias - gyro_bias).norm(), 1e-9);
  // O is gravity-aligned: the IMU's attitude in O undoes the tilt.
  const Eigen::Matrix3d R_odom_imu = colocation.filter().state().q.toRotationMatrix();
  EXPECT_LT((R_odom_imu * R_tilt.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-6);
  // At rest it stays at rest.
  EXPECT_LT(pose->v_odom.norm(), 1e-6);
}

TEST(Colocation, AMovingIntervalDoesNotInitialise) {
  Colocation colocation(RoomConfig());
  for (std::int64_t t = 0; t < 1'000'000'000; t += kImuPeriodNs) {
    // Shaking: 1 m/s^2 alternating along x.
    const double a = (t / kImuPeriodNs) % 2 == 0 ? 1.0 : -1.0;
    colocation.AddImu({t, Eigen::Vector3d(a, 0, kG), Eigen::Vector3d::Zero()});
  }
  EXPECT_EQ(colocation.status(), FilterStatus::kInitialising);
}

TEST(Colocation, DropsAndCountsBadImuReadings) {
  Colocation colocation(RoomConfig());
  FeedRest(colocation, 0, 300'000'000);
  ASSERT_NE(colocation.status(), FilterStatus::kInitialising);
  const ColocationCounters before = colocation.counters();
  EXPECT_FALSE(colocation.AddImu(AtRest(300'000'000)).has_value());  // duplicate
  EXPECT_FALSE(colocation.AddImu(AtRest(200'000'000)).has_value());  // out of order
  EXPECT_FALSE(colocation.AddImu({305'000'000, Eigen::Vector3d(NAN, 0, kG), Eigen::Vector3d::Zero()}).has_value());
  EXPECT_EQ(colocation.counters().imu_out_of_order, before.imu_out_of_order + 2);
  EXPECT_EQ(colocation.counters().imu_non_finite, before.imu_non_finite + 1);
  EXPECT_TRUE(colocation.AddImu(AtRest(305'000'000)).has_value());
}

TEST(Colocation, AnImuGapLongerThanTheBoundReinitialises) {
  ColocationConfig config = RoomConfig();
  config.max_imu_gap_s = 0.1;
  Colocation colocation(config);
  FeedRest(colocation, 0, 300'000'000);
  ASSERT_NE(colocation.status(), FilterStatus::kInitialising);
  // A short gap is bridged.
  colocation.AddImu(AtRest(350'000'000));
  EXPECT_EQ(colocation.counters().imu_gaps, 0u);
  // A long one restarts the initialisation, keeping the virtual pose for continuity.
  const Eigen::Isometry3d before = colocation.LatestPose()->X_virtual_base;
  colocation.AddImu(AtRest(1'000'000'000));
  EXPECT_EQ(colocation.counters().imu_gaps, 1u);
  EXPECT_EQ(colocation.status(), FilterStatus::kInitialising);
  EXPECT_THAT(colocation.last_reinitialisation(), ::testing::HasSubstr("IMU gap of 650 ms"));
  FeedRest(colocation, 1'005'000'000, 1'300'000'000);
  ASSERT_NE(colocation.status(), FilterStatus::kInitialising);
  EXPECT_LT((colocation.LatestPose()->X_virtual_base.translation() - before.translation()).norm(), 1e-6);
}

TEST(Colocation, FiltersPointsAndFlagsScansWithoutEffectivePoints) {
  ColocationConfig config = RoomConfig();
  config.blind_radius_m = 0.3;
  config.max_range_m = 5;
  Colocation colocation(config);
  FeedRest(colocation, 0, 300'000'000);
  // Before initialisation ends, scans are counted, not used: here it has ended.
  const std::vector<Eigen::Vector3d> room = RoomPoints();
  std::vector<LidarPoint> scan = ScanOf(SeenFrom(PlanarPose(0, 0, 0, 0.2), room, 4.0, 5));
  std::size_t near = 0;  // floor points under the lidar, inside the blind radius
  for (const LidarPoint& p : scan) near += p.position.norm() < 0.3 ? 1 : 0;
  LidarPoint nan_point;
  nan_point.position = Eigen::Vector3f(NAN, 0, 0);
  LidarPoint blind;
  blind.position = Eigen::Vector3f(0.1, 0, 0);
  LidarPoint far;
  far.position = Eigen::Vector3f(50, 0, 0);
  scan.push_back(nan_point);
  scan.push_back(blind);
  scan.push_back(far);
  colocation.AddScan(300'000'000, scan);
  FeedRest(colocation, 305'000'000, 320'000'000);
  std::vector<ScanReport> reports = colocation.TakeScanReports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].skipped, "");  // the first scan starts the map
  EXPECT_EQ(reports[0].valid_points, scan.size() - 3 - near);
  EXPECT_EQ(colocation.counters().points_non_finite, 1u);
  EXPECT_EQ(colocation.counters().points_blind, 1u + near);
  EXPECT_EQ(colocation.counters().points_far, 1u);
  EXPECT_GT(colocation.real_map().points(), 100u);

  // A scan of three points cannot be matched: skipped with the flag, the filter untouched.
  const NavState state = colocation.filter().state();
  colocation.AddScan(350'000'000, ScanOf({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}));
  FeedRest(colocation, 325'000'000, 360'000'000);
  reports = colocation.TakeScanReports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].skipped, "no effective points");
  EXPECT_EQ(colocation.counters().scans_no_effective_points, 1u);
  EXPECT_LT((colocation.filter().state().p - state.p).norm(), 1e-3);

  // An out-of-order scan is dropped and counted.
  colocation.AddScan(340'000'000, scan);
  reports = colocation.TakeScanReports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].skipped, "out of order");
}

// Standing still in the room with the drift term: the virtual map is the room moved by a
// known transform and the calibration is off by 0.2 m and 1.5 deg; the filter must find it.
TEST(Colocation, TheDriftTermFindsTheCalibrationErrorWhileStanding) {
  const Eigen::Isometry3d X_virtual_room = PlanarPose(1.0, -2.0, 0.3);
  ColocationConfig config = RoomConfig();
  config.X_imu_lidar = PlanarPose(0, 0, 0, 0.2);
  // The IMU stands at the room's origin; the calibration believes it is elsewhere.
  config.initial_X_virtual_base = PlanarPose(0.12, 0.16, 1.5 * M_PI / 180) * X_virtual_room;
  Colocation colocation(config);
  std::vector<Eigen::Vector3d> virtual_points;
  for (const Eigen::Vector3d& p : RoomPoints()) virtual_points.push_back(X_virtual_room * p);
  colocation.SetStaticVirtualMap(virtual_points);
  const std::vector<LidarPoint> scan = ScanOf(SeenFrom(PlanarPose(0, 0, 0, 0.2), RoomPoints(), 5.0, 5));
  std::int64_t t = 0;
  FeedRest(colocation, t, 300'000'000);
  for (int k = 0; k < 10; ++k) {
    const std::int64_t stamp = 300'000'000 + k * 50'000'000;
    colocation.AddScan(stamp, scan);
    FeedRest(colocation, stamp + kImuPeriodNs, stamp + 50'000'000);
  }
  EXPECT_EQ(colocation.status(), FilterStatus::kTracking);
  const Eigen::Isometry3d X = colocation.LatestPose()->X_virtual_base;
  EXPECT_LT((X.translation() - X_virtual_room.translation()).head<2>().norm(), 0.01);
  EXPECT_LT(std::abs(Eigen::AngleAxisd(X.linear().transpose() * X_virtual_room.linear()).angle()), 0.1 * M_PI / 180);
}

TEST(ColocationConfig, ReadsYamlAndRejectsBadValues) {
  const ColocationConfig config = ColocationConfig::FromConfig(ConfigNode::FromString(
      "drift_term: false\nextrinsics: {imu_lidar: {x: 0.05, z: 0.2}}\nsolver: {max_iterations: 4}\n", "test"));
  EXPECT_FALSE(config.drift_term);
  EXPECT_DOUBLE_EQ(config.X_imu_lidar.translation().z(), 0.2);
  EXPECT_EQ(config.filter.max_iterations, 4);
  EXPECT_THROW(ColocationConfig::FromConfig(ConfigNode::FromString("points: {blind_radius_m: -1}\n", "test")), ConfigError);
  EXPECT_THROW(ColocationConfig::FromConfig(ConfigNode::FromString("map_alignment: {method: icp}\n", "test")), ConfigError);
  // The GICP baseline replaces the drift term: both at once is a mistake.
  EXPECT_THROW(ColocationConfig::FromConfig(ConfigNode::FromString("map_alignment: {method: gicp}\n", "test")), ConfigError);
}

}  // namespace
}  // namespace svr::colocation
