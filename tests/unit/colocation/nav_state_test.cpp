#include "svr/colocation/nav_state.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "svr/colocation/lis_filter.h"
#include "svr/geometry/so3.h"

namespace svr::colocation {
namespace {

constexpr double kG = 9.80665;

// A body driving a circle at constant speed and yaw rate, level: the IMU (at the body origin)
// reads the centripetal acceleration plus the support force, and the yaw rate.
struct ConstantTurn {
  double speed = 0.6;     // m/s
  double yaw_rate = 0.5;  // rad/s

  Eigen::Vector3d Position(double t) const {
    const double r = speed / yaw_rate;
    return {r * std::sin(yaw_rate * t), r * (1 - std::cos(yaw_rate * t)), 0};
  }
  double Yaw(double t) const { return yaw_rate * t; }
  Eigen::Vector3d Velocity(double t) const { return speed * Eigen::Vector3d(std::cos(Yaw(t)), std::sin(Yaw(t)), 0); }
  Eigen::Vector3d Accel() const { return {0, speed * yaw_rate, kG}; }
  Eigen::Vector3d Gyro() const { return {0, 0, yaw_rate}; }
};

TEST(PropagateNominal, ConstantTurnMatchesTheClosedFormPose) {
  const ConstantTurn turn;
  NavState x;
  x.v = turn.Velocity(0);
  const double dt = 0.005;
  const int steps = 2000;  // 10 s, more than 3/4 of a circle
  for (int k = 0; k < steps; ++k) PropagateNominal(x, turn.Accel(), turn.Gyro(), dt);
  const double t = steps * dt;
  EXPECT_LT((x.p - turn.Position(t)).norm(), 1e-4);
  EXPECT_LT((x.v - turn.Velocity(t)).norm(), 1e-4);
  EXPECT_NEAR(geometry::YawOf(x.q.toRotationMatrix()), std::remainder(turn.Yaw(t), 2 * M_PI), 1e-9);
}

TEST(PropagateNominal, FilterPropagationFollowsTheTurnAndGrowsTheCovariance) {
  const ConstantTurn turn;
  LisFilter filter(LisFilterConfig{}, ImuNoiseDensities{});
  NavState x;
  x.v = turn.Velocity(0);
  filter.Initialize(0, x, StateMatrix::Identity() * 1e-6, Eigen::Isometry3d::Identity(), Matrix6d::Identity());
  const std::int64_t dt_ns = 5'000'000;
  for (int k = 1; k <= 1000; ++k) filter.Propagate({k * dt_ns, turn.Accel(), turn.Gyro()});
  EXPECT_LT((filter.state().p - turn.Position(5.0)).norm(), 1e-4);
  // Position uncertainty grows without measurements.
  EXPECT_GT(filter.covariance()(0, 0), 1e-6);
  EXPECT_THROW(filter.Propagate({1000 * dt_ns, turn.Accel(), turn.Gyro()}), std::invalid_argument);
  EXPECT_THROW(filter.Propagate({1001 * dt_ns, Eigen::Vector3d(NAN, 0, 0), turn.Gyro()}), std::invalid_argument);
}

TEST(BoxPlus, BoxMinusInvertsIt) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.3);
  NavState x;
  x.q = geometry::ExpQuaternion(Eigen::Vector3d(0.3, -0.2, 1.0));
  x.p = {1, 2, 3};
  ErrorVector dx;
  for (int i = 0; i < kStateDim; ++i) dx(i) = n(rng);
  EXPECT_LT((BoxMinus(BoxPlus(x, dx), x) - dx).norm(), 1e-12);
}

// F against central differences of the discrete step: column j is
// (step(x [+] e_j h) [-] step(x) - (step(x [-] e_j h) [-] step(x))) / 2h.
TEST(ErrorStateTransition, MatchesNumericalDifferentiation) {
  NavState x;
  x.p = {0.5, -1, 0.2};
  x.v = {0.4, 0.3, -0.05};
  x.q = geometry::ExpQuaternion(Eigen::Vector3d(0.1, -0.05, 0.8));
  x.accel_bias = {0.03, -0.02, 0.05};
  x.gyro_bias = {0.002, -0.001, 0.003};
  x.gravity = {0.01, -0.02, -kG};
  const Eigen::Vector3d accel(0.7, -0.4, 9.6), gyro(0.3, -0.2, 1.1);
  const double dt = 0.005;
  StateMatrix F, Q;
  ErrorStateTransition(x, accel, gyro, dt, ImuNoiseDensities{}, F, Q);

  NavState reference = x;
  PropagateNominal(reference, accel, gyro, dt);
  const double h = 1e-6;
  StateMatrix numeric;
  for (int j = 0; j < kStateDim; ++j) {
    ErrorVector e = ErrorVector::Zero();
    e(j) = h;
    NavState plus = BoxPlus(x, e), minus = BoxPlus(x, -e);
    PropagateNominal(plus, accel, gyro, dt);
    PropagateNominal(minus, accel, gyro, dt);
    numeric.col(j) = (BoxMinus(plus, reference) - BoxMinus(minus, reference)) / (2 * h);
  }
  EXPECT_LT((F - numeric).cwiseAbs().maxCoeff(), 1e-7) << "F:\n" << F << "\nnumeric:\n" << numeric;
  // Q: the densities squared times dt on the velocity, angle and bias blocks, zero elsewhere.
  const ImuNoiseDensities noise;
  EXPECT_DOUBLE_EQ(Q(kVel, kVel), noise.accel_noise * noise.accel_noise * dt);
  EXPECT_DOUBLE_EQ(Q(kRot + 2, kRot + 2), noise.gyro_noise * noise.gyro_noise * dt);
  EXPECT_DOUBLE_EQ(Q(kGyroBias, kGyroBias), noise.gyro_bias_walk * noise.gyro_bias_walk * dt);
  EXPECT_DOUBLE_EQ(Q(kPos, kPos), 0.0);
}

TEST(ImuNoiseDensities, RejectsNegativeOrNaN) {
  ImuNoiseDensities noise;
  noise.gyro_noise = -1;
  EXPECT_THROW(noise.Validate(), std::invalid_argument);
  noise.gyro_noise = NAN;
  EXPECT_THROW(noise.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace svr::colocation
