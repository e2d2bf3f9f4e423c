#include "svr/vehicle/wheel_odometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace svr::vehicle {
namespace {

using ::testing::HasSubstr;

/// Standard errors in a statistical bound; see imu_model_test.cpp.
constexpr double kSigmas = 5.0;

/// Dead reckoning and the bicycle model both move on closed-form arcs; over 500 steps their
/// rounding differs by ~1e-13 m. 1e-9 m leaves margin and still catches any first-order scheme.
constexpr double kArcTolerance_m = 1e-9;

WheelOdometryConfig NoiseFree() {
  WheelOdometryConfig c;
  c.speed_slip_std = 0;
  c.speed_noise_std_m_s = 0;
  c.yaw_rate_slip_std = 0;
  c.yaw_rate_noise_std_rad_s = 0;
  return c;
}

VehicleState Moving(double speed, double steer) {
  VehicleState s;
  s.speed = speed;
  s.steer = steer;
  return s;
}

struct Moments {
  double mean;
  double variance;
};

Moments MomentsOf(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  return {mean, var / static_cast<double>(v.size() - 1)};
}

TEST(WheelOdometry, AtRestReadsExactlyZero) {
  WheelOdometry odometry(WheelOdometryConfig{}, 0.2);
  VehicleState s = Moving(0.0, 0.3);
  for (int i = 0; i < 100; ++i) {
    s.t = i * 0.02;
    const WheelOdometrySample m = odometry.Measure(s);
    ASSERT_EQ(m.speed_m_s, 0.0);
    ASSERT_EQ(m.yaw_rate_rad_s, 0.0);
    ASSERT_EQ(m.t, s.t);
  }
}

TEST(WheelOdometry, NoiseFreeReadsSpeedAndBicycleYawRate) {
  WheelOdometry odometry(NoiseFree(), 0.2);
  // 0.8 m/s at steer 0.2 rad: yaw rate 0.8 tan(0.2) / 0.2 = 0.8 * 0.202710 / 0.2 = 0.810840 rad/s.
  const WheelOdometrySample m = odometry.Measure(Moving(0.8, 0.2));
  EXPECT_EQ(m.speed_m_s, 0.8);
  EXPECT_NEAR(m.yaw_rate_rad_s, 0.810840, 1e-6);
}

TEST(WheelOdometry, NoiseCombinesSlipAndAdditiveTerms) {
  // Speed: v = 0.8 m/s, var = (0.8 * 0.02)^2 + 0.005^2 = 2.56e-4 + 2.5e-5 = 2.81e-4 (m/s)^2.
  // Yaw rate: w = 0.810840 rad/s, var = (w * 0.03)^2 + 0.01^2 = 5.917e-4 + 1e-4 = 6.917e-4.
  // N = 20000: the means are unbiased within 5 sigma / sqrt(N); the variances within
  // 5 sqrt(2 / (N - 1)) = 0.05 relative (chi-square, as in imu_model_test.cpp).
  const WheelOdometryConfig c;
  WheelOdometry odometry(c, 0.2);
  constexpr int kN = 20000;
  std::vector<double> speeds;
  std::vector<double> yaw_rates;
  for (int i = 0; i < kN; ++i) {
    const WheelOdometrySample m = odometry.Measure(Moving(0.8, 0.2));
    speeds.push_back(m.speed_m_s);
    yaw_rates.push_back(m.yaw_rate_rad_s);
  }
  const double w = 0.8 * std::tan(0.2) / 0.2;
  const double speed_var = std::pow(0.8 * c.speed_slip_std, 2) + std::pow(c.speed_noise_std_m_s, 2);
  const double yaw_var = std::pow(w * c.yaw_rate_slip_std, 2) + std::pow(c.yaw_rate_noise_std_rad_s, 2);
  ASSERT_NEAR(speed_var, 2.81e-4, 1e-10);
  const Moments sm = MomentsOf(speeds);
  const Moments ym = MomentsOf(yaw_rates);
  EXPECT_NEAR(sm.mean, 0.8, kSigmas * std::sqrt(speed_var / kN));
  EXPECT_NEAR(ym.mean, w, kSigmas * std::sqrt(yaw_var / kN));
  const double bound = kSigmas * std::sqrt(2.0 / (kN - 1));
  EXPECT_NEAR(sm.variance / speed_var, 1.0, bound);
  EXPECT_NEAR(ym.variance / yaw_var, 1.0, bound);
}

TEST(WheelOdometry, ScaleErrorBiasesTheSpeed) {
  // A wheel radius 5 % too small for the encoder scale reads 5 % fast: 0.5 * 1.05 = 0.525 m/s.
  WheelOdometryConfig c = NoiseFree();
  c.speed_scale_error = 0.05;
  WheelOdometry odometry(c, 0.2);
  EXPECT_NEAR(odometry.Measure(Moving(0.5, 0.0)).speed_m_s, 0.525, 1e-15);
}

TEST(WheelOdometry, SameSeedGivesBitIdenticalReadingsAndAnotherSeedDiffers) {
  const auto run = [](std::uint64_t seed) {
    WheelOdometryConfig c;
    c.seed = seed;
    WheelOdometry odometry(c, 0.2);
    std::vector<WheelOdometrySample> out;
    for (int i = 0; i < 500; ++i) out.push_back(odometry.Measure(Moving(0.6, 0.1 * std::sin(i * 0.01))));
    return out;
  };
  const auto a = run(11);
  const auto b = run(11);
  const auto c = run(12);
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].speed_m_s, b[i].speed_m_s);
    ASSERT_EQ(a[i].yaw_rate_rad_s, b[i].yaw_rate_rad_s);
    if (a[i].speed_m_s != c[i].speed_m_s) ++differing;
  }
  EXPECT_EQ(differing, 500);
}

TEST(WheelOdometry, RejectsBadConfig) {
  WheelOdometryConfig c;
  c.speed_slip_std = -0.1;
  try {
    WheelOdometry odometry(c, 0.2);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("WheelOdometryConfig.speed_slip_std must be finite and >= 0 (got -0.1)"));
  }
  EXPECT_THROW(WheelOdometry(WheelOdometryConfig{}, 0.0), std::invalid_argument);
}

TEST(IntegrateArc, QuarterCircleAndTurnInPlace) {
  // 1 m/s at 1 rad/s for pi/2 s: a quarter of the unit circle centred at (0, 1), ending at
  // (1, 1) heading +y.
  const PlanarPose p = IntegrateArc(PlanarPose{}, 1.0, 1.0, M_PI / 2);
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  EXPECT_NEAR(p.y, 1.0, 1e-15);
  EXPECT_NEAR(p.yaw, M_PI / 2, 1e-15);
  const PlanarPose q = IntegrateArc(PlanarPose{}, 0.0, 2.0, 1.0);
  EXPECT_EQ(q.x, 0.0);
  EXPECT_EQ(q.y, 0.0);
  EXPECT_EQ(q.yaw, 2.0);
}

TEST(DeadReckoner, NoiseFreeReadingsRetraceASteadyTurn) {
  // Half lock at 1 m/s for 5 s (0.8 of a lap on R = 0.96578 m): the readings are constant,
  // so each interval is the exact arc the bicycle model drove.
  const VehicleParams params;
  const BicycleModel model(params);
  WheelOdometry odometry(NoiseFree(), params.wheelbase_m);
  VehicleState s = Moving(1.0, 0.5 * params.max_steer_rad);
  ActuatorCommand hold;
  hold.steer = 0.5;
  hold.throttle = 1.0;
  DeadReckoner reckoner;
  reckoner.Update(odometry.Measure(s));
  for (int i = 0; i < 500; ++i) {
    s = model.Step(s, hold, 0.01);
    reckoner.Update(odometry.Measure(s));
  }
  EXPECT_NEAR(reckoner.pose().x, s.x, kArcTolerance_m);
  EXPECT_NEAR(reckoner.pose().y, s.y, kArcTolerance_m);
  EXPECT_NEAR(reckoner.pose().yaw, s.yaw, kArcTolerance_m);
}

TEST(DeadReckoner, SlipNoiseMakesThePoseDriftButStaysBounded) {
  // 10 s straight at 1 m/s with default noise, 100 Hz. Along track: 1000 speed errors of std
  // hypot(0.02, 0.005) = 0.0206 m/s, each over 0.01 s: std 0.0206 * 0.01 * sqrt(1000) = 6.5e-3 m.
  // Across track: the heading random-walks with 0.01 rad/s * 0.01 s = 1e-4 rad per step, a
  // rate q = (1e-4)^2 / 0.01 = 1e-6 rad^2/s, and the lateral error is its integral:
  // std sqrt(q T^3 / 3) = sqrt(1e-6 * 1000 / 3) = 0.018 m (the trapezoid's averaging of
  // neighbours makes both a little smaller). So the pose must be off, yet within 0.1 m (over
  // 5 sigma) of the end of the 10 m line.
  const VehicleParams params;
  WheelOdometry odometry(WheelOdometryConfig{}, params.wheelbase_m);
  DeadReckoner reckoner;
  VehicleState s = Moving(1.0, 0.0);
  for (int i = 0; i <= 1000; ++i) {
    s.t = i * 0.01;
    s.x = s.t;
    reckoner.Update(odometry.Measure(s));
  }
  const double error = std::hypot(reckoner.pose().x - 10.0, reckoner.pose().y);
  EXPECT_GT(error, 0.0);
  EXPECT_LT(error, 0.1);
}

TEST(DeadReckoner, RejectsSamplesThatDoNotAdvanceInTime) {
  DeadReckoner reckoner;
  WheelOdometrySample m;
  m.t = 1.0;
  reckoner.Update(m);
  try {
    reckoner.Update(m);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("sample.t (1 s) must be after the previous sample's (1 s)"));
  }
}

}  // namespace
}  // namespace svr::vehicle
