#include "svr/sim/lidar.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_test_worlds.h"

namespace svr::sim {
namespace {

using testing::GroundWorld;
using testing::InvalidArgumentOf;
using ::testing::HasSubstr;
using testing::MakeBox;
using testing::RoomWorld;

// Embree intersects in float32 and points are stored as float: ~1e-6 m at 5 m; 1e-5 m margin.
constexpr double kFloatDistanceTolerance = 1e-5;
// Every noisy range must lie within this many sigmas of the true one: a Gaussian exceeds 5
// sigma with probability 5.7e-7, so even 1000 points pass for any seed with probability
// > 0.999 (the test is deterministic for its seed; the bound keeps it so for others).
constexpr double kNoiseBoundSigmas = 5;

constexpr world::InstanceId kWallId = 5;

// A wall whose face x = 5 faces the origin, 4 m wide and 3 m tall.
world::World WallAheadWorld() {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("wall", kWallId, 5, 6, -2, 2, 3, "wall"));
  return w;
}

// A base at (0, 0, 0) with the lidar 0.2 m above it.
LidarConfig PlanarAt02(double noise_sigma) {
  LidarConfig c = LidarConfig::Planar2D();
  c.range_noise_sigma_m = noise_sigma;
  c.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 0.2);
  return c;
}

double Azimuth(const svr::LidarPoint& p) { return std::atan2(p.position.y(), p.position.x()); }

// The points of a scan that hit the wall, with their column index.
struct WallReturn {
  int column;
  svr::LidarPoint point;
};
std::vector<WallReturn> WallReturns(const LidarScanResult& scan, const LidarModel& model) {
  std::vector<WallReturn> out;
  const double step = 2 * M_PI / model.config().horizontal_samples;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.instances[i] != kWallId) continue;
    double azimuth = Azimuth(scan.points[i]);
    if (azimuth < 0) azimuth += 2 * M_PI;
    const int column =
        static_cast<int>(std::lround(azimuth / step)) % model.config().horizontal_samples;
    out.push_back({column, scan.points[i]});
  }
  return out;
}

TEST(LidarModel, BeamAtAWallReturnsItsDistanceExactlyWithoutNoise) {
  const Scene scene(WallAheadWorld());
  LidarModel lidar(PlanarAt02(0));
  const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  const std::vector<WallReturn> returns = WallReturns(scan, lidar);
  // The wall spans azimuths within atan(2 / 5) = 21.8° of +x: at 0.5° per column, ~87 columns.
  ASSERT_GE(returns.size(), 80U);
  for (const auto& r : returns) {
    // Range to the plane x = 5 at azimuth a is 5 / cos a.
    const double a = 2 * M_PI * r.column / lidar.config().horizontal_samples;
    const double range = r.point.position.head<2>().norm();
    EXPECT_NEAR(range, 5 / std::cos(a), kFloatDistanceTolerance) << "column " << r.column;
    EXPECT_NEAR(r.point.position.x(), 5, kFloatDistanceTolerance) << "column " << r.column;
    EXPECT_NEAR(r.point.position.z(), 0, kFloatDistanceTolerance);  // elevation 0
  }
}

TEST(LidarModel, NoisyRangesStayWithinTheNoiseBoundAndHaveTheConfiguredSpread) {
  const Scene scene(WallAheadWorld());
  constexpr double kSigma = 0.02;
  LidarModel lidar(PlanarAt02(kSigma));
  double sum = 0;
  double sum_sq = 0;
  int n = 0;
  for (int s = 0; s < 5; ++s) {
    const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 0.1 * s);
    for (const auto& r : WallReturns(scan, lidar)) {
      const double a = 2 * M_PI * r.column / lidar.config().horizontal_samples;
      const double error = r.point.position.head<2>().norm() - 5 / std::cos(a);
      EXPECT_LT(std::abs(error), kNoiseBoundSigmas * kSigma) << "column " << r.column;
      sum += error;
      sum_sq += error * error;
      ++n;
    }
  }
  ASSERT_GT(n, 400);
  // Sample mean within 5 standard errors of 0; sample std within 15% of sigma (its relative
  // standard error is 1 / sqrt(2 n) ~ 3% for n ~ 440).
  const double mean = sum / n;
  const double std_dev = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_LT(std::abs(mean), 5 * kSigma / std::sqrt(n));
  EXPECT_NEAR(std_dev, kSigma, 0.15 * kSigma);
}

TEST(LidarModel, RingsAndTimeOffsetsFollowTheBeamTableAndTheColumnTime) {
  const Scene scene(RoomWorld(6));
  LidarConfig config = LidarConfig::Spinning16();
  config.range_noise_sigma_m = 0;
  config.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 1);
  LidarModel lidar(config);
  const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 12.5);
  EXPECT_EQ(scan.rays_cast, 16U * 1800U);
  EXPECT_EQ(scan.points.size(), scan.rays_cast);  // in a room every beam hits
  EXPECT_EQ(scan.stamp_s, 12.5);
  const std::vector<double> elevations = config.Elevations();
  ASSERT_EQ(elevations.size(), 16U);
  EXPECT_DOUBLE_EQ(elevations.front(), -15);
  EXPECT_DOUBLE_EQ(elevations.back(), 15);
  // The column period is 1 / (1800 * 10 Hz) = 55.6 us.
  constexpr double kColumnPeriod = 1.0 / 18000;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const svr::LidarPoint& p = scan.points[i];
    // Column-major order: point i is column i / 16, ring i % 16.
    const int column = static_cast<int>(i / 16);
    EXPECT_EQ(p.ring, i % 16);
    const double elevation = std::atan2(p.position.z(), p.position.head<2>().norm());
    EXPECT_NEAR(elevation, elevations[p.ring] * M_PI / 180, 1e-5) << "point " << i;
    EXPECT_NEAR(p.time_offset_s, column * kColumnPeriod, 1e-8) << "point " << i;  // float32
    double azimuth = Azimuth(p);
    if (azimuth < -1e-9) azimuth += 2 * M_PI;
    EXPECT_NEAR(azimuth, 2 * M_PI * column / 1800, 1e-5) << "point " << i;
  }
}

TEST(LidarModel, IntensityFollowsReflectivityAndIncidenceAngle) {
  const Scene scene(WallAheadWorld());  // "wall" material: reflectivity 0.8
  LidarModel lidar(PlanarAt02(0));
  const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  for (const auto& r : WallReturns(scan, lidar)) {
    const double a = 2 * M_PI * r.column / lidar.config().horizontal_samples;
    EXPECT_NEAR(r.point.intensity, 255 * 0.8 * std::cos(a), 1e-3) << "column " << r.column;
  }
}

TEST(LidarModel, DropoutRateMatchesTheConfiguredProbability) {
  const Scene scene(RoomWorld(6));
  LidarConfig config = LidarConfig::Spinning16();
  config.dropout_probability = 0.1;
  config.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 1);
  LidarModel lidar(config);
  const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  // Every ray hits, so returns + dropped = rays; each is dropped independently: binomial with
  // n = 28 800, p = 0.1, standard deviation sqrt(p (1 - p) / n) = 0.0018 of the rate.
  ASSERT_EQ(scan.points.size() + scan.dropped, scan.rays_cast);
  const double n = static_cast<double>(scan.rays_cast);
  const double rate = static_cast<double>(scan.dropped) / n;
  EXPECT_NEAR(rate, 0.1, 5 * std::sqrt(0.1 * 0.9 / n));
}

TEST(LidarModel, SurfacesNearerThanMinRangeBlockTheBeamWithoutAReturn) {
  world::World w = WallAheadWorld();
  w.boxes.push_back(MakeBox("post", 9, 0.05, 0.07, -0.01, 0.01, 1));  // 5 cm ahead
  const Scene scene(w);
  LidarModel lidar(PlanarAt02(0));  // min range 0.1 m
  const LidarScanResult scan = lidar.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    EXPECT_NE(scan.instances[i], 9);
    EXPECT_GT(std::abs(Azimuth(scan.points[i])), 0.1) << "the post hides the wall behind it";
  }
}

// The base drives at v = 2 m/s straight at the wall x = 5 during the 0.1 s sweep. Column j
// fires at t_j = j / 7200 s from x = v t_j, and is reported as measured (in the lidar frame at
// firing time), so in the cloud the wall at that column appears at x = 5 - v t_j instead of 5:
// the last column (j = 719, azimuth -0.5°) shows it v * 0.09986 s = 0.1997 m closer.
TEST(LidarModel, MotionDuringTheSweepShiftsTheWallByTheDistanceDriven) {
  const Scene scene(WallAheadWorld());
  LidarModel lidar(PlanarAt02(0));
  constexpr double kSpeed = 2.0;
  constexpr double kStart = 3.0;
  const auto X_world_base_at = [&](double t) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation().x() = kSpeed * (t - kStart);
    return X;
  };
  const LidarScanResult scan = lidar.Scan(scene, X_world_base_at, kStart);
  const int last = lidar.config().horizontal_samples - 1;
  const double t_last = lidar.ColumnTimeOffset(last);
  EXPECT_NEAR(t_last, 719.0 / 7200, 1e-12);
  bool seen_first = false;
  bool seen_last = false;
  for (const auto& r : WallReturns(scan, lidar)) {
    if (r.column == 0) {
      seen_first = true;
      EXPECT_NEAR(r.point.position.x(), 5, kFloatDistanceTolerance);
    }
    if (r.column == last) {
      seen_last = true;
      EXPECT_NEAR(r.point.position.x(), 5 - kSpeed * t_last, kFloatDistanceTolerance);
      EXPECT_NEAR(r.point.time_offset_s, t_last, 1e-7);
    }
  }
  EXPECT_TRUE(seen_first);
  EXPECT_TRUE(seen_last);
  EXPECT_TRUE(scan.X_world_lidar.translation().isApprox(Eigen::Vector3d(0, 0, 0.2)));
}

TEST(LidarModel, SameSeedGivesIdenticalScansAndAnotherSeedOtherNoise) {
  const Scene scene(RoomWorld(6));
  LidarConfig config = LidarConfig::Spinning16();
  config.dropout_probability = 0.05;
  config.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 1);
  const auto bytes = [](const LidarScanResult& s) {
    std::vector<unsigned char> out(s.points.size() * sizeof(svr::LidarPoint));
    if (!out.empty()) std::memcpy(out.data(), s.points.data(), out.size());
    return out;
  };
  LidarModel a(config);
  LidarModel b(config);
  config.seed = 2;
  LidarModel other(config);
  const LidarScanResult a1 = a.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  const LidarScanResult b1 = b.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  const LidarScanResult a2 = a.Scan(scene, Eigen::Isometry3d::Identity(), 0.1);
  const LidarScanResult b2 = b.Scan(scene, Eigen::Isometry3d::Identity(), 0.1);
  const LidarScanResult o1 = other.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(bytes(a1), bytes(b1));
  EXPECT_EQ(a1.instances, b1.instances);
  EXPECT_EQ(bytes(a2), bytes(b2));
  EXPECT_NE(bytes(a1), bytes(a2));  // each scan draws fresh noise
  EXPECT_NE(bytes(a1), bytes(o1));
}

TEST(LidarModel, ResultsDoNotDependOnTheNumberOfThreads) {
  const Scene scene(RoomWorld(6));
  LidarConfig config = LidarConfig::Spinning16();
  config.dropout_probability = 0.05;
  config.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 1);
  config.threads = 1;
  LidarModel one(config);
  config.threads = 2;
  LidarModel two(config);
  const LidarScanResult s1 = one.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  const LidarScanResult s2 = two.Scan(scene, Eigen::Isometry3d::Identity(), 0);
  ASSERT_EQ(s1.points.size(), s2.points.size());
  EXPECT_EQ(
      std::memcmp(s1.points.data(), s2.points.data(), s1.points.size() * sizeof(svr::LidarPoint)),
      0);
}

TEST(LidarConfig, PresetsAreValidAndMatchTheirDescription) {
  const LidarConfig spinning = LidarConfig::Spinning16();
  EXPECT_NO_THROW(spinning.Validate());
  EXPECT_EQ(spinning.Elevations().size(), 16U);
  EXPECT_EQ(spinning.horizontal_samples, 1800);
  const LidarConfig planar = LidarConfig::Planar2D();
  EXPECT_NO_THROW(planar.Validate());
  EXPECT_EQ(planar.Elevations(), std::vector<double>{0.0});
  EXPECT_DOUBLE_EQ(planar.min_range_m, 0.1);
  EXPECT_DOUBLE_EQ(planar.max_range_m, 8);
}

TEST(LidarConfig, ValidateNamesTheOffendingFieldAndValue) {
  LidarConfig c = LidarConfig::Spinning16();
  c.rate_hz = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }),
              HasSubstr("LidarConfig: rate_hz must be finite and > 0, got 0"));
  c = LidarConfig::Spinning16();
  c.dropout_probability = 1;
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }),
              HasSubstr("LidarConfig: dropout_probability must be in [0, 1), got 1"));
  c = LidarConfig::Spinning16();
  c.max_range_m = 0.2;
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }), HasSubstr("max_range_m must be"));
  c = LidarConfig::Planar2D();
  c.elevations_deg = {0, 95};
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }),
              HasSubstr("elevations_deg[1] must be in [-90, 90], got 95"));
  c = LidarConfig::Planar2D();
  c.X_base_lidar.linear() *= 2;
  EXPECT_THAT(InvalidArgumentOf([&] { LidarModel model(c); }), HasSubstr("X_base_lidar"));
}

}  // namespace
}  // namespace svr::sim
