#include "svr/vehicle/imu_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace svr::vehicle {
namespace {

using ::testing::HasSubstr;

/// Statistical bounds are k standard errors wide. With k = 5 a correct model fails a given
/// check with probability 6e-7; the seeds are fixed, so the tests are deterministic anyway and
/// the bound only has to be honest about what the sample size resolves.
constexpr double kSigmas = 5.0;

/// Noise-free readings are a rotation and a few products of numbers of order 10: exact to a few
/// ulp of 9.8 (~2e-15). 1e-12 is far above that and far below any modelling term.
constexpr double kExactTolerance = 1e-12;

ImuModelConfig RestingConfig() {
  ImuModelConfig c;
  c.noise = ImuNoise::ConsumerMems();
  c.noise.accel_bias_random_walk = 0;  // constant biases: the mean is gravity + initial bias
  c.noise.gyro_bias_random_walk = 0;
  return c;
}

RigidBodyState AtRest() {
  RigidBodyState s;
  s.q_world_base = Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
  return s;
}

TEST(IdealImuReading, AtRestAndLevelReadsPlusGAlongUp) {
  const ImuSample s = IdealImuReading(AtRest(), Eigen::Isometry3d::Identity());
  EXPECT_NEAR(s.accel.x(), 0.0, kExactTolerance);
  EXPECT_NEAR(s.accel.y(), 0.0, kExactTolerance);
  EXPECT_EQ(s.accel.z(), 9.80665);
  EXPECT_EQ(s.gyro, Eigen::Vector3d::Zero());
}

TEST(ImuModel, AtRestReadsGravityPlusBias) {
  // ConsumerMems at 200 Hz (dt = 5 ms): white-noise std per sample
  //   accel 3.9227e-3 / sqrt(0.005) = 0.055475 m/s^2,  gyro 8.7266e-5 / sqrt(0.005) = 1.2341e-3 rad/s.
  // The mean of N = 20000 samples (100 s) has standard error sigma / sqrt(20000): 3.92e-4 m/s^2
  // and 8.73e-6 rad/s, so 5 sigma is 1.96e-3 m/s^2 and 4.4e-5 rad/s, at least ten times below
  // the biases (0.03, -0.02, 0.04) m/s^2 and (3, -2, 1) mrad/s it has to show.
  ImuModel imu(RestingConfig());
  constexpr int kN = 20000;
  constexpr double kDt = 0.005;
  Eigen::Vector3d accel_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < kN; ++i) {
    const ImuSample s = imu.Measure(AtRest(), kDt);
    accel_sum += s.accel;
    gyro_sum += s.gyro;
  }
  const ImuNoise& n = imu.config().noise;
  const double accel_bound = kSigmas * n.accel_noise_density / std::sqrt(kDt) / std::sqrt(kN);
  const double gyro_bound = kSigmas * n.gyro_noise_density / std::sqrt(kDt) / std::sqrt(kN);
  const Eigen::Vector3d expected_accel = Eigen::Vector3d(0, 0, 9.80665) + n.initial_accel_bias;
  const Eigen::Vector3d accel_mean = accel_sum / kN;
  const Eigen::Vector3d gyro_mean = gyro_sum / kN;
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(accel_mean(axis), expected_accel(axis), accel_bound) << "axis " << axis;
    EXPECT_NEAR(gyro_mean(axis), n.initial_gyro_bias(axis), gyro_bound) << "axis " << axis;
  }
  EXPECT_LT(accel_bound, 0.1 * n.initial_accel_bias.cwiseAbs().minCoeff());
  EXPECT_LT(gyro_bound, 0.1 * n.initial_gyro_bias.cwiseAbs().minCoeff());
}

TEST(ImuModel, AtRestWithDriftingBiasReadsGravityPlusTheReportedBias) {
  // With the bias random walks on, each sample reports the bias it carries; subtracting it
  // leaves gravity plus white noise, bounded as in the test above (N = 4000: 4.4e-3 m/s^2).
  ImuModelConfig c;
  ImuModel imu(c);
  constexpr int kN = 4000;
  constexpr double kDt = 0.005;
  Eigen::Vector3d residual_sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < kN; ++i) {
    const ImuSample s = imu.Measure(AtRest(), kDt);
    if (i == 0) {
      EXPECT_EQ(s.accel_bias, c.noise.initial_accel_bias);  // the first sample: the initial bias
    }
    residual_sum += s.accel - s.accel_bias;
  }
  const double bound = kSigmas * c.noise.accel_noise_density / std::sqrt(kDt) / std::sqrt(kN);
  const Eigen::Vector3d mean = residual_sum / kN;
  EXPECT_NEAR(mean.x(), 0.0, bound);
  EXPECT_NEAR(mean.y(), 0.0, bound);
  EXPECT_NEAR(mean.z(), 9.80665, bound);
  EXPECT_NE(imu.accel_bias(), c.noise.initial_accel_bias);  // it did drift
}

TEST(ImuModel, IdealNoiseReadsExactlyGravityAndZeroRate) {
  ImuModelConfig c;
  c.noise = ImuNoise::Ideal();
  ImuModel imu(c);
  for (int i = 0; i < 10; ++i) {
    const ImuSample s = imu.Measure(AtRest(), 0.01);
    EXPECT_NEAR(s.accel.x(), 0.0, kExactTolerance);
    EXPECT_NEAR(s.accel.y(), 0.0, kExactTolerance);
    EXPECT_EQ(s.accel.z(), 9.80665);
    EXPECT_EQ(s.gyro, Eigen::Vector3d::Zero());
  }
}

TEST(ImuModel, WhiteNoiseStdIsDensityOverSqrtDt) {
  // dt = 10 ms: sigma_a = 3.9227e-3 / 0.1 = 0.039227 m/s^2, sigma_g = 8.7266e-4 rad/s. The
  // sample variance s^2 of N draws has (N - 1) s^2 / sigma^2 ~ chi^2(N - 1), relative standard
  // deviation sqrt(2 / (N - 1)) = 0.0100 for N = 20000: |s^2 / sigma^2 - 1| < 5 * 0.0100.
  ImuModelConfig c;
  c.noise = ImuNoise::ConsumerMems();
  c.noise.initial_accel_bias.setZero();
  c.noise.initial_gyro_bias.setZero();
  c.noise.accel_bias_random_walk = 0;
  c.noise.gyro_bias_random_walk = 0;
  ImuModel imu(c);
  constexpr int kN = 20000;
  constexpr double kDt = 0.01;
  std::vector<Eigen::Vector3d> accel_noise;
  std::vector<Eigen::Vector3d> gyro_noise;
  for (int i = 0; i < kN; ++i) {
    const ImuSample s = imu.Measure(AtRest(), kDt);
    accel_noise.push_back(s.accel - Eigen::Vector3d(0, 0, 9.80665));
    gyro_noise.push_back(s.gyro);
  }
  const auto variance = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : v) mean += x;
    mean /= static_cast<double>(v.size());
    Eigen::Vector3d var = Eigen::Vector3d::Zero();
    for (const auto& x : v) var += (x - mean).cwiseAbs2();
    return Eigen::Vector3d(var / static_cast<double>(v.size() - 1));
  };
  const double sigma_a = c.noise.accel_noise_density / std::sqrt(kDt);
  const double sigma_g = c.noise.gyro_noise_density / std::sqrt(kDt);
  const double bound = kSigmas * std::sqrt(2.0 / (kN - 1));
  const Eigen::Vector3d va = variance(accel_noise);
  const Eigen::Vector3d vg = variance(gyro_noise);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(va(axis) / (sigma_a * sigma_a), 1.0, bound) << "axis " << axis;
    EXPECT_NEAR(vg(axis) / (sigma_g * sigma_g), 1.0, bound) << "axis " << axis;
  }
}

TEST(ImuModel, BiasRandomWalkVarianceGrowsLinearlyInTime) {
  // After k steps of dt each bias component has moved by a sum of k N(0, (rw sqrt(dt))^2)
  // steps: variance rw^2 k dt. Over M = 2000 IMUs (seeds 1..2000) x 3 axes = 6000 values the
  // variance estimate has relative standard deviation sqrt(2 / 6000) = 0.018, bound 5x = 0.091.
  // ConsumerMems, dt = 10 ms: accel rw^2 k dt = (4e-4)^2 * 0.25 = 4e-8 at k = 25, 1.6e-7 at
  // k = 100; gyro (2e-5)^2 k dt = 1e-10 and 4e-10.
  constexpr int kImus = 2000;
  constexpr double kDt = 0.01;
  const std::vector<int> checkpoints = {25, 100};
  std::vector<double> accel_var(checkpoints.size(), 0.0);
  std::vector<double> gyro_var(checkpoints.size(), 0.0);
  ImuModelConfig c;
  for (int m = 0; m < kImus; ++m) {
    c.noise.seed = static_cast<std::uint64_t>(m) + 1;
    ImuModel imu(c);
    std::size_t next = 0;
    for (int k = 0; k <= checkpoints.back(); ++k) {
      const ImuSample s = imu.Measure(AtRest(), kDt);
      if (k == checkpoints[next]) {
        accel_var[next] += (s.accel_bias - c.noise.initial_accel_bias).squaredNorm();
        gyro_var[next] += (s.gyro_bias - c.noise.initial_gyro_bias).squaredNorm();
        ++next;
      }
    }
  }
  const double bound = kSigmas * std::sqrt(2.0 / (3.0 * kImus));
  for (std::size_t i = 0; i < checkpoints.size(); ++i) {
    const double time = checkpoints[i] * kDt;
    const double expected_a = std::pow(c.noise.accel_bias_random_walk, 2) * time;
    const double expected_g = std::pow(c.noise.gyro_bias_random_walk, 2) * time;
    EXPECT_NEAR(accel_var[i] / (3.0 * kImus) / expected_a, 1.0, bound) << "k = " << checkpoints[i];
    EXPECT_NEAR(gyro_var[i] / (3.0 * kImus) / expected_g, 1.0, bound) << "k = " << checkpoints[i];
  }
}

TEST(ImuModel, SteadyTurnReadsYawRateAndCentripetalAcceleration) {
  // Bicycle model at half lock and 1 m/s: yaw rate w = v tan(0.2042) / 0.2 = 1.035432 rad/s,
  // centripetal acceleration v w = 1.035432 m/s^2 toward the centre (+y, left), nothing along x.
  const VehicleParams params;
  const BicycleModel model(params);
  VehicleState s;
  s.speed = 1.0;
  s.steer = 0.5 * params.max_steer_rad;
  ActuatorCommand hold;
  hold.steer = 0.5;
  hold.throttle = 1.0;
  for (int i = 0; i < 100; ++i) s = model.Step(s, hold, 0.01);
  const double w = std::tan(0.2042) / 0.2;
  ASSERT_NEAR(w, 1.035432, 1e-6);

  const ImuSample reading = IdealImuReading(ToRigidBodyState(s, params, 0.1), Eigen::Isometry3d::Identity());
  EXPECT_NEAR(reading.gyro.z(), w, kExactTolerance);
  EXPECT_NEAR(reading.gyro.x(), 0.0, kExactTolerance);
  EXPECT_NEAR(reading.accel.x(), 0.0, kExactTolerance);
  EXPECT_NEAR(reading.accel.y(), 1.0 * w, kExactTolerance);
  EXPECT_NEAR(reading.accel.z(), 9.80665, kExactTolerance);

  // The same through the noisy model: one sample, bias and 5 sigma of white noise apart.
  ImuModelConfig c;
  ImuModel imu(c);
  const ImuSample noisy = imu.Measure(ToRigidBodyState(s, params, 0.1), 0.01);
  const double sigma_g = c.noise.gyro_noise_density / std::sqrt(0.01);
  const double sigma_a = c.noise.accel_noise_density / std::sqrt(0.01);
  EXPECT_NEAR(noisy.gyro.z() - noisy.gyro_bias.z(), w, kSigmas * sigma_g);
  EXPECT_NEAR(noisy.accel.y() - noisy.accel_bias.y(), w, kSigmas * sigma_a);
}

TEST(ImuModel, LeverArmAddsTangentialAndCentripetalTerms) {
  // IMU at p = (0.1, 0.05, 0.08) m on a base spinning at w = 2 rad/s and speeding up at
  // alpha = 3 rad/s^2 about z (base origin not accelerating):
  //   alpha x p       = (-3 * 0.05, 3 * 0.1, 0)  = (-0.15, 0.3, 0)
  //   w x (w x p)     = -w^2 (p_x, p_y, 0)        = (-0.4, -0.2, 0)
  //   sum             = (-0.55, 0.1, 0), plus +g along z.
  RigidBodyState body = AtRest();
  body.omega_base = Eigen::Vector3d(0, 0, 2);
  body.alpha_base = Eigen::Vector3d(0, 0, 3);
  Eigen::Isometry3d X_base_imu = Eigen::Isometry3d::Identity();
  X_base_imu.translation() = Eigen::Vector3d(0.1, 0.05, 0.08);
  const ImuSample s = IdealImuReading(body, X_base_imu);
  EXPECT_NEAR(s.accel.x(), -0.55, kExactTolerance);
  EXPECT_NEAR(s.accel.y(), 0.1, kExactTolerance);
  EXPECT_NEAR(s.accel.z(), 9.80665, kExactTolerance);
  EXPECT_NEAR(s.gyro.z(), 2.0, kExactTolerance);
}

TEST(ImuModel, MountingRotationExpressesReadingsInTheImuFrame) {
  // IMU x along base y (R_base_imu = Rz(+90 deg)): a base acceleration of 1 m/s^2 forward reads
  // as R_imu_base (1, 0, g) = (0, -1, g).
  RigidBodyState body;  // yaw 0: world and base coincide
  body.a_world_base = Eigen::Vector3d(1, 0, 0);
  Eigen::Isometry3d X_base_imu = Eigen::Isometry3d::Identity();
  X_base_imu.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ImuSample s = IdealImuReading(body, X_base_imu);
  EXPECT_NEAR(s.accel.x(), 0.0, kExactTolerance);
  EXPECT_NEAR(s.accel.y(), -1.0, kExactTolerance);
  EXPECT_NEAR(s.accel.z(), 9.80665, kExactTolerance);
  // Mounted upside down (Rx(180 deg)): at rest it reads -g along its own z, and a left turn
  // as a negative z rate.
  body = RigidBodyState{};
  body.omega_base = Eigen::Vector3d(0, 0, 1);
  X_base_imu.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  s = IdealImuReading(body, X_base_imu);
  EXPECT_NEAR(s.accel.z(), -9.80665, kExactTolerance);
  EXPECT_NEAR(s.gyro.z(), -1.0, kExactTolerance);
}

TEST(ImuModel, SameSeedGivesBitIdenticalSamplesAndAnotherSeedDiffers) {
  const auto run = [](std::uint64_t seed) {
    ImuModelConfig c;
    c.noise.seed = seed;
    ImuModel imu(c);
    std::vector<ImuSample> samples;
    RigidBodyState body = AtRest();
    for (int i = 0; i < 1000; ++i) {
      body.t = i * 0.005;
      body.omega_base.z() = std::sin(body.t);
      samples.push_back(imu.Measure(body, 0.005));
    }
    return samples;
  };
  const auto a = run(7);
  const auto b = run(7);
  const auto c = run(8);
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].accel, b[i].accel) << "sample " << i;
    ASSERT_EQ(a[i].gyro, b[i].gyro) << "sample " << i;
    ASSERT_EQ(a[i].accel_bias, b[i].accel_bias) << "sample " << i;
    if (a[i].accel != c[i].accel || a[i].gyro != c[i].gyro) ++differing;
  }
  EXPECT_EQ(differing, 1000);
}

TEST(ImuModel, RejectsBadIntervalTruthAndConfig) {
  ImuModel imu{ImuModelConfig{}};
  try {
    static_cast<void>(imu.Measure(AtRest(), 0.0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ImuModel::Measure.dt must be finite and > 0 (got 0)"));
  }
  RigidBodyState bad = AtRest();
  bad.omega_base.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(imu.Measure(bad, 0.01), std::invalid_argument);
  bad = AtRest();
  bad.q_world_base.coeffs().setZero();
  EXPECT_THROW(imu.Measure(bad, 0.01), std::invalid_argument);

  ImuModelConfig c;
  c.noise.gyro_noise_density = -1;
  try {
    static_cast<void>(ImuModel{c});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ImuNoise.gyro_noise_density must be finite and >= 0 (got -1)"));
  }
  c = ImuModelConfig{};
  c.X_base_imu.linear() *= 1.01;  // scaled: not a rotation
  try {
    static_cast<void>(ImuModel{c});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ImuModelConfig.X_base_imu must have a rotation as its linear part"));
  }
}

TEST(ToRigidBodyStates, FiniteDifferencesAgreeWithTheBicycleModel) {
  // Full throttle from rest along yaw 0.5: dv/dt = 0.8 - 0.1 v until the 1 m/s limit. The
  // central difference of the speed matches that to the drag integration error (2e-4, see
  // bicycle_test) plus O(dt^2 * jerk) = 1e-4 * 0.08: 1e-3.
  const VehicleParams params;
  const BicycleModel model(params);
  VehicleState s;
  s.yaw = 0.5;
  std::vector<VehicleState> states = {s};
  ActuatorCommand go;
  go.throttle = 1.0;
  for (int i = 0; i < 100; ++i) states.push_back(s = model.Step(s, go, 0.01));
  const std::vector<RigidBodyState> bodies = ToRigidBodyStates(states, params, 0.1);
  ASSERT_EQ(bodies.size(), states.size());
  for (std::size_t k = 1; k + 1 < states.size(); ++k) {
    const Eigen::Vector3d a_base = bodies[k].q_world_base.conjugate() * bodies[k].a_world_base;
    EXPECT_NEAR(a_base.x(), 0.8 - 0.1 * states[k].speed, 1e-3) << "k = " << k;
    EXPECT_NEAR(a_base.y(), 0.0, kExactTolerance);
    EXPECT_NEAR(bodies[k].v_world_base.norm(), states[k].speed, kExactTolerance);
    EXPECT_EQ(bodies[k].p_world_base.z(), 0.1);
  }
}

TEST(ToRigidBodyStates, RejectsTimesThatDoNotIncrease) {
  std::vector<VehicleState> states(2);
  states[0].t = 1.0;
  states[1].t = 1.0;
  try {
    static_cast<void>(ToRigidBodyStates(states, VehicleParams{}, 0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("times must strictly increase (state 1 at t = 1 s follows t = 1 s)"));
  }
}

}  // namespace
}  // namespace svr::vehicle
