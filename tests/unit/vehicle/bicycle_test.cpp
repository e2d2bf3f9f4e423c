#include "svr/vehicle/bicycle.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace svr::vehicle {
namespace {

using ::testing::HasSubstr;

/// Arcs are integrated in closed form, so a steady turn is a circle up to double rounding:
/// ~1e-16 m per step over 1000 steps plus the conditioning of the circle fit, ~1e-12 m. 1e-9 m
/// leaves margin and would still catch any Euler or Runge-Kutta scheme, whose radial drift at
/// 10 ms steps and 1 m/s is 1e-6 m or more.
constexpr double kTurnRadiusTolerance_m = 1e-9;

/// The speed-dependent drag is explicit within a 5 ms sub-step: the speed error against the
/// exact exponential is about h * drag * a / 2 per second = 0.005 * 0.1 * 0.8 / 2 = 2e-4 m/s.
constexpr double kDragIntegrationTolerance = 1e-3;

constexpr double kDt = 0.01;  // s, a 100 Hz simulation step

struct Circle {
  Eigen::Vector2d center;
  double radius;
};

// Algebraic (Kasa) least-squares circle: x^2 + y^2 + D x + E y + F = 0, on points shifted to
// their mean for conditioning. Exact for points on a circle.
Circle FitCircle(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d q = points[i] - mean;
    A.row(static_cast<Eigen::Index>(i)) << q.x(), q.y(), 1.0;
    b(static_cast<Eigen::Index>(i)) = -q.squaredNorm();
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c(-0.5 * s(0), -0.5 * s(1));
  return {c + mean, std::sqrt(c.squaredNorm() - s(2))};
}

ActuatorCommand Command(double steer, double throttle, double brake = 0) {
  ActuatorCommand c;
  c.steer = steer;
  c.throttle = throttle;
  c.brake = brake;
  return c;
}

TEST(VehicleParams, DefaultsAreTheLimoAndValid) {
  const VehicleParams p;
  EXPECT_NO_THROW(p.Validate());
  // LIMO: R = L / tan(28 deg) + track / 2 = 0.2 / 0.53171 + 0.086 = 0.46215 m; the default
  // max_steer_rad 0.4084 is that figure rounded to 4 digits, hence the 1e-4 m.
  EXPECT_NEAR(p.MinTurningRadius(), 0.2 / std::tan(28.0 * M_PI / 180.0) + 0.086, 1e-4);
}

TEST(VehicleParams, ValidateNamesTheBadField) {
  VehicleParams p;
  p.wheelbase_m = 0;
  try {
    p.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("VehicleParams.wheelbase_m must be finite and > 0 (got 0)"));
  }
  p = VehicleParams{};
  p.max_steer_rad = 1.6;  // beyond pi/2
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = VehicleParams{};
  p.max_accel_m_s2 = 0.1;  // below rolling resistance 0.2: full throttle would not move it
  try {
    p.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("max_accel_m_s2 (0.1) must exceed rolling_resistance_m_s2 (0.2)"));
  }
  p = VehicleParams{};
  p.max_substep_s = 0;
  EXPECT_THROW(BicycleModel{p}, std::invalid_argument);
}

TEST(BicycleModel, SteadyTurnHasTheRadiusTheSteerAngleImplies) {
  const BicycleModel model{VehicleParams{}};
  // Half lock: delta = 0.5 * 0.4084 = 0.2042 rad, R = 0.2 / tan(0.2042) = 0.96578 m.
  const double delta = 0.5 * model.params().max_steer_rad;
  const double expected_radius = 0.2 / std::tan(delta);
  ASSERT_NEAR(expected_radius, 0.96578, 1e-5);

  // Start in the steady state at the speed limit (full throttle holds it there: drive
  // 1.0 - rolling 0.2 - drag 0.1 = 0.7 m/s^2 > 0), heading +x at the origin: the circle's
  // centre is then R to the left, at (0, R).
  VehicleState s;
  s.speed = 1.0;
  s.steer = delta;
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 1000; ++i) {  // 10 s, 10 m, 1.65 laps
    s = model.Step(s, Command(0.5, 1.0), kDt);
    points.emplace_back(s.x, s.y);
    ASSERT_EQ(s.speed, 1.0);
    ASSERT_EQ(s.steer, delta);
  }
  const Circle fit = FitCircle(points);
  EXPECT_NEAR(fit.radius, expected_radius, kTurnRadiusTolerance_m);
  EXPECT_NEAR(fit.center.x(), 0.0, kTurnRadiusTolerance_m);
  EXPECT_NEAR(fit.center.y(), expected_radius, kTurnRadiusTolerance_m);
  // Yaw rate v / R = 1 / 0.96578 = 1.03543 rad/s.
  EXPECT_NEAR(s.YawRate(0.2), 1.0 / expected_radius, 1e-12);
  EXPECT_NEAR(s.LateralAccel(0.2), 1.0 / expected_radius, 1e-12);
}

TEST(BicycleModel, TurnFromRestSettlesOnTheRadiusTheSteerAngleImplies) {
  const BicycleModel model{VehicleParams{}};
  // Full right lock from rest: steer reaches -0.4084 rad after 0.4084 / 3 = 0.136 s, the speed
  // reaches the 1 m/s limit after 1.34 s (see SpeedRisesAlongTheDragCurveToTheLimit). From
  // t = 2 s the path is a circle of R = 0.2 / tan(0.4084) = 0.46215 m, clockwise.
  const double expected_radius = 0.2 / std::tan(model.params().max_steer_rad);
  VehicleState s;
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 800; ++i) {
    s = model.Step(s, Command(-1.0, 1.0), kDt);
    if (s.t >= 2.0) points.emplace_back(s.x, s.y);
  }
  EXPECT_EQ(s.speed, 1.0);
  EXPECT_EQ(s.steer, -model.params().max_steer_rad);
  EXPECT_LT(s.YawRate(0.2), 0.0);
  EXPECT_NEAR(FitCircle(points).radius, expected_radius, kTurnRadiusTolerance_m);
}

TEST(BicycleModel, DrivesStraightAtConstantSpeed) {
  const BicycleModel model{VehicleParams{}};
  VehicleState s;
  s.yaw = 0.3;
  s.speed = 1.0;
  for (int i = 0; i < 500; ++i) s = model.Step(s, Command(0, 1.0), kDt);
  // 5 s at 1 m/s along yaw 0.3: (5 cos 0.3, 5 sin 0.3) = (4.7767, 1.4776).
  EXPECT_NEAR(s.x, 5.0 * std::cos(0.3), 1e-12);
  EXPECT_NEAR(s.y, 5.0 * std::sin(0.3), 1e-12);
  EXPECT_EQ(s.yaw, 0.3);
  EXPECT_EQ(s.speed, 1.0);
  EXPECT_NEAR(s.t, 5.0, 1e-12);
  EXPECT_EQ(s.accel, 0.0);
  EXPECT_EQ(s.YawRate(0.2), 0.0);
}

TEST(BicycleModel, SpeedRisesAlongTheDragCurveToTheLimit) {
  const BicycleModel model{VehicleParams{}};
  // dv/dt = 1.0 - 0.2 - 0.1 v  =>  v(t) = 8 (1 - exp(-0.1 t)): v(1 s) = 0.76130 m/s, and
  // v = 1 m/s (the limit) at t = -10 ln(7/8) = 1.3353 s.
  VehicleState s;
  double max_speed_seen = 0;
  for (int i = 0; i < 300; ++i) {
    s = model.Step(s, Command(0, 1.0), kDt);
    max_speed_seen = std::max(max_speed_seen, s.speed);
    if (i + 1 == 100) {
      EXPECT_NEAR(s.speed, 8.0 * (1.0 - std::exp(-0.1)), kDragIntegrationTolerance);
    }
    if (i + 1 == 133) {
      EXPECT_LT(s.speed, 1.0);  // t = 1.33 s
    }
    if (i + 1 == 134) {
      EXPECT_EQ(s.speed, 1.0);  // t = 1.34 s
    }
  }
  EXPECT_EQ(max_speed_seen, 1.0);
  EXPECT_EQ(s.speed, 1.0);
}

TEST(BicycleModel, SteeringRateLimitReachesFullLockAfterAngleOverRate) {
  const BicycleModel model{VehicleParams{}};
  // 0.4084 rad at 3 rad/s: full lock after 0.136133 s. At 1 ms steps: not yet at 0.136 s,
  // there at 0.137 s; meanwhile every step turns by exactly rate * dt.
  constexpr double kStep = 0.001;
  VehicleState s;
  for (int i = 1; i <= 137; ++i) {
    s = model.Step(s, Command(1.0, 0), kStep);
    if (i <= 136) {
      ASSERT_NEAR(s.steer_rate, 3.0, 1e-9) << "step " << i;
      ASSERT_LT(s.steer, 0.4084) << "step " << i;
    }
  }
  EXPECT_EQ(s.steer, 0.4084);
  s = model.Step(s, Command(1.0, 0), kStep);
  EXPECT_EQ(s.steer, 0.4084);
  EXPECT_EQ(s.steer_rate, 0.0);
}

TEST(BicycleModel, BrakingStopsWithoutReversing) {
  VehicleParams params;
  params.allow_reverse = true;  // even when reversing is possible, braking never reverses
  const BicycleModel model{params};
  // Full brake from 1 m/s: dv/dt = -(2.0 + 0.2 + 0.1 v), so v(t) = 23 exp(-0.1 t) - 22,
  // stopping at T = 10 ln(23/22) = 0.44452 s after 230 (1 - 22/23) - 22 T = 0.22061 m.
  VehicleState s;
  s.speed = 1.0;
  int steps_to_stop = 0;
  for (int i = 0; i < 300; ++i) {
    s = model.Step(s, Command(0, 0, 1.0), kDt);
    ASSERT_GE(s.speed, 0.0);
    if (s.speed > 0) steps_to_stop = i + 1;
  }
  EXPECT_EQ(steps_to_stop, 44);  // still moving at 0.44 s, stopped at 0.45 s
  EXPECT_EQ(s.speed, 0.0);
  EXPECT_NEAR(s.x, 0.22061, kDragIntegrationTolerance);
  // Released brake and no throttle: rolling resistance holds it like static friction.
  const double x_stopped = s.x;
  for (int i = 0; i < 100; ++i) s = model.Step(s, Command(0, 0, 0), kDt);
  EXPECT_EQ(s.speed, 0.0);
  EXPECT_EQ(s.x, x_stopped);
}

TEST(BicycleModel, ThrottleBelowResistanceDoesNotStartTheVehicle) {
  const BicycleModel model{VehicleParams{}};
  // 0.15 * 1.0 m/s^2 of drive against 0.2 m/s^2 rolling resistance: stays put.
  VehicleState s;
  for (int i = 0; i < 100; ++i) s = model.Step(s, Command(0, 0.15), kDt);
  EXPECT_EQ(s.speed, 0.0);
  EXPECT_EQ(s.x, 0.0);
}

TEST(BicycleModel, ReverseGearDrivesBackwardsOnlyWhenAllowed) {
  ActuatorCommand reverse = Command(0, 1.0);
  reverse.reverse = true;

  const BicycleModel forward_only{VehicleParams{}};
  VehicleState s;
  for (int i = 0; i < 100; ++i) s = forward_only.Step(s, reverse, kDt);
  EXPECT_EQ(s.speed, 0.0);
  EXPECT_EQ(s.x, 0.0);
  EXPECT_EQ(s.clamped_commands, 100U);  // every step asked for the disallowed gear

  VehicleParams params;
  params.allow_reverse = true;
  const BicycleModel model{params};
  s = VehicleState{};
  for (int i = 0; i < 300; ++i) s = model.Step(s, reverse, kDt);
  EXPECT_EQ(s.speed, -0.5);  // the reverse speed limit
  EXPECT_LT(s.x, 0.0);
  EXPECT_EQ(s.clamped_commands, 0U);
}

TEST(BicycleModel, RejectsNonFiniteCommandsAndDurations) {
  const BicycleModel model{VehicleParams{}};
  const VehicleState s;
  try {
    static_cast<void>(model.Step(s, Command(std::numeric_limits<double>::quiet_NaN(), 0), kDt));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ActuatorCommand.steer must be finite (got nan)"));
  }
  EXPECT_THROW(model.Step(s, Command(0, std::numeric_limits<double>::infinity()), kDt),
               std::invalid_argument);
  EXPECT_THROW(model.Step(s, Command(0, 0, -std::numeric_limits<double>::infinity()), kDt),
               std::invalid_argument);
  try {
    static_cast<void>(model.Step(s, Command(0, 0), 0.0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("BicycleModel::Step.dt must be in (0, 10] (got 0)"));
  }
  VehicleState bad;
  bad.yaw = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(model.Step(bad, Command(0, 0), kDt), std::invalid_argument);
}

TEST(BicycleModel, ClampsOutOfRangeCommandsAndCountsThem) {
  const BicycleModel model{VehicleParams{}};
  VehicleState clamped;
  VehicleState in_range;
  clamped = model.Step(clamped, Command(2.5, 1.7, -0.3), kDt);
  in_range = model.Step(in_range, Command(1.0, 1.0, 0.0), kDt);
  EXPECT_EQ(clamped.clamped_commands, 1U);
  EXPECT_EQ(in_range.clamped_commands, 0U);
  EXPECT_EQ(clamped.steer, in_range.steer);
  EXPECT_EQ(clamped.speed, in_range.speed);
  clamped = model.Step(clamped, Command(0.2, 0.5), kDt);
  EXPECT_EQ(clamped.clamped_commands, 1U);  // carried on, not increased by an in-range command
}

TEST(BicycleModel, SameInputsGiveBitIdenticalTrajectories) {
  const BicycleModel model{VehicleParams{}};
  const auto run = [&model] {
    std::vector<VehicleState> states;
    VehicleState s;
    for (int i = 0; i < 2000; ++i) {
      const double t = i * kDt;
      s = model.Step(s, Command(std::sin(0.7 * t), 0.5 + 0.5 * std::cos(0.3 * t), t > 15 ? 0.4 : 0.0),
                     kDt);
      states.push_back(s);
    }
    return states;
  };
  const std::vector<VehicleState> a = run();
  const std::vector<VehicleState> b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x, b[i].x);
    ASSERT_EQ(a[i].y, b[i].y);
    ASSERT_EQ(a[i].yaw, b[i].yaw);
    ASSERT_EQ(a[i].speed, b[i].speed);
    ASSERT_EQ(a[i].steer, b[i].steer);
  }
}

TEST(BicycleModel, OneStepEqualsTheSameDurationInSubsteps) {
  const BicycleModel model{VehicleParams{}};
  // With steer already at the target and the speed at the limit, a 0.1 s step (20 sub-steps)
  // and ten 0.01 s steps move along the same arc: equal to rounding.
  VehicleState start;
  start.speed = 1.0;
  start.steer = 0.3;
  const ActuatorCommand c = Command(0.3 / 0.4084, 1.0);
  const VehicleState one = model.Step(start, c, 0.1);
  VehicleState ten = start;
  for (int i = 0; i < 10; ++i) ten = model.Step(ten, c, 0.01);
  EXPECT_NEAR(one.x, ten.x, 1e-14);
  EXPECT_NEAR(one.y, ten.y, 1e-14);
  EXPECT_NEAR(one.yaw, ten.yaw, 1e-14);
}

TEST(Pose3, IsXWorldBaseAtTheRearAxle) {
  VehicleState s;
  s.x = 1.0;
  s.y = 2.0;
  s.yaw = M_PI / 2;
  const Eigen::Isometry3d X_world_base = Pose3(s, 0.05);
  // A point 1 m ahead of the rear axle in base lies 1 m along +y (the heading) in the world.
  const Eigen::Vector3d p_world = X_world_base * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p_world.x(), 1.0, 1e-15);
  EXPECT_NEAR(p_world.y(), 3.0, 1e-15);
  EXPECT_NEAR(p_world.z(), 0.05, 1e-15);
}

}  // namespace
}  // namespace svr::vehicle
