#include "svr/vehicle/imu_model.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "validation.h"

namespace svr::vehicle {

namespace {

using detail::RequireFinite;
using detail::RequireNonNegative;
using detail::RequirePositive;

void RequireFiniteVector(const char* where, const char* field, const Eigen::Vector3d& v) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string(where) + "." + field + " must be finite (got " +
                                detail::FormatValue(v.x()) + ", " + detail::FormatValue(v.y()) +
                                ", " + detail::FormatValue(v.z()) + ")");
  }
}

Eigen::Vector3d NormalVector(NormalSampler& normal) {
  // Named temporaries fix the draw order (the order of evaluation of constructor arguments
  // is unspecified).
  const double x = normal.Normal();
  const double y = normal.Normal();
  const double z = normal.Normal();
  return {x, y, z};
}

}  // namespace

ImuNoise ImuNoise::Ideal() { return ImuNoise{}; }

ImuNoise ImuNoise::ConsumerMems() {
  ImuNoise n;
  n.accel_noise_density = 400e-6 * kStandardGravity;                   // 400 ug/sqrt(Hz)
  n.gyro_noise_density = 0.005 * 3.14159265358979323846 / 180.0;      // 0.005 deg/s/sqrt(Hz)
  n.accel_bias_random_walk = 4e-4;
  n.gyro_bias_random_walk = 2e-5;
  n.initial_accel_bias = Eigen::Vector3d(0.03, -0.02, 0.04);
  n.initial_gyro_bias = Eigen::Vector3d(0.003, -0.002, 0.001);
  return n;
}

void ImuNoise::Validate() const {
  const char* s = "ImuNoise";
  RequireNonNegative(s, "accel_noise_density", accel_noise_density);
  RequireNonNegative(s, "accel_bias_random_walk", accel_bias_random_walk);
  RequireNonNegative(s, "gyro_noise_density", gyro_noise_density);
  RequireNonNegative(s, "gyro_bias_random_walk", gyro_bias_random_walk);
  RequireFiniteVector(s, "initial_accel_bias", initial_accel_bias);
  RequireFiniteVector(s, "initial_gyro_bias", initial_gyro_bias);
}

void ImuModelConfig::Validate() const {
  noise.Validate();
  RequireFiniteVector("ImuModelConfig", "X_base_imu.translation", X_base_imu.translation());
  const Eigen::Matrix3d R = X_base_imu.linear();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det_error = std::abs(R.determinant() - 1.0);
  if (!R.allFinite() || !(orthogonality <= kRotationTolerance) || !(det_error <= kRotationTolerance)) {
    throw std::invalid_argument(
        "ImuModelConfig.X_base_imu must have a rotation as its linear part (max |R^T R - I| = " +
        detail::FormatValue(orthogonality) + ", |det R - 1| = " + detail::FormatValue(det_error) +
        ", tolerance " + detail::FormatValue(kRotationTolerance) + ")");
  }
  RequirePositive("ImuModelConfig", "gravity_m_s2", gravity_m_s2);
}

ImuSample IdealImuReading(const RigidBodyState& truth, const Eigen::Isometry3d& X_base_imu,
                          double gravity_m_s2) {
  const Eigen::Matrix3d R_world_base = truth.q_world_base.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_base_imu = X_base_imu.linear();
  const Eigen::Matrix3d R_imu_world = (R_world_base * R_base_imu).transpose();
  const Eigen::Vector3d& p_base_imu = X_base_imu.translation();
  const Eigen::Vector3d& w = truth.omega_base;
  // Acceleration of the IMU point: base origin plus tangential and centripetal lever-arm terms.
  const Eigen::Vector3d lever_base = truth.alpha_base.cross(p_base_imu) + w.cross(w.cross(p_base_imu));
  const Eigen::Vector3d a_world_imu = truth.a_world_base + R_world_base * lever_base;
  const Eigen::Vector3d g_world(0, 0, -gravity_m_s2);

  ImuSample sample;
  sample.t = truth.t;
  sample.accel = R_imu_world * (a_world_imu - g_world);
  sample.gyro = R_base_imu.transpose() * w;
  return sample;
}

ImuModel::ImuModel(const ImuModelConfig& config)
    : config_(config),
      normal_(config.noise.seed),
      accel_bias_(config.noise.initial_accel_bias),
      gyro_bias_(config.noise.initial_gyro_bias) {
  config_.Validate();
}

ImuSample ImuModel::Measure(const RigidBodyState& truth, double dt) {
  RequirePositive("ImuModel::Measure", "dt", dt);
  const char* s = "RigidBodyState";
  RequireFinite(s, "t", truth.t);
  RequireFiniteVector(s, "p_world_base", truth.p_world_base);
  RequireFiniteVector(s, "v_world_base", truth.v_world_base);
  RequireFiniteVector(s, "a_world_base", truth.a_world_base);
  RequireFiniteVector(s, "omega_base", truth.omega_base);
  RequireFiniteVector(s, "alpha_base", truth.alpha_base);
  const double q_norm = truth.q_world_base.norm();
  if (!std::isfinite(q_norm) || q_norm == 0) {
    throw std::invalid_argument("RigidBodyState.q_world_base must be a finite, non-zero quaternion (norm " +
                                detail::FormatValue(q_norm) + ")");
  }

  const ImuNoise& n = config_.noise;
  const double sqrt_dt = std::sqrt(dt);
  const Eigen::Vector3d accel_white = NormalVector(normal_);
  const Eigen::Vector3d gyro_white = NormalVector(normal_);
  const Eigen::Vector3d accel_walk = NormalVector(normal_);
  const Eigen::Vector3d gyro_walk = NormalVector(normal_);

  ImuSample sample = IdealImuReading(truth, config_.X_base_imu, config_.gravity_m_s2);
  sample.accel += accel_bias_ + (n.accel_noise_density / sqrt_dt) * accel_white;
  sample.gyro += gyro_bias_ + (n.gyro_noise_density / sqrt_dt) * gyro_white;
  sample.accel_bias = accel_bias_;
  sample.gyro_bias = gyro_bias_;

  accel_bias_ += (n.accel_bias_random_walk * sqrt_dt) * accel_walk;
  gyro_bias_ += (n.gyro_bias_random_walk * sqrt_dt) * gyro_walk;
  return sample;
}

namespace {

// The planar motion of the base from one vehicle state and its two time derivatives.
RigidBodyState PlanarMotion(const VehicleState& state, double wheelbase_m, double base_height_m,
                            double accel, double yaw_accel) {
  const double yaw_rate = state.YawRate(wheelbase_m);
  const Eigen::Matrix3d R_world_base =
      Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  RigidBodyState body;
  body.t = state.t;
  body.p_world_base = Eigen::Vector3d(state.x, state.y, base_height_m);
  body.q_world_base = Eigen::Quaterniond(Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()));
  body.v_world_base = R_world_base * Eigen::Vector3d(state.speed, 0, 0);
  body.a_world_base = R_world_base * Eigen::Vector3d(accel, state.speed * yaw_rate, 0);
  body.omega_base = Eigen::Vector3d(0, 0, yaw_rate);
  body.alpha_base = Eigen::Vector3d(0, 0, yaw_accel);
  return body;
}

// Central difference of f over the sequence at k (one-sided at the ends).
template <class F>
double Derivative(const std::vector<VehicleState>& states, std::size_t k, F f) {
  if (states.size() < 2) return 0.0;
  const std::size_t lo = k == 0 ? 0 : k - 1;
  const std::size_t hi = k + 1 == states.size() ? k : k + 1;
  return (f(states[hi]) - f(states[lo])) / (states[hi].t - states[lo].t);
}

}  // namespace

RigidBodyState ToRigidBodyState(const VehicleState& state, const VehicleParams& params,
                                double base_height_m) {
  const double L = params.wheelbase_m;
  const double c = std::cos(state.steer);
  const double yaw_accel =
      (state.accel * std::tan(state.steer) + state.speed * state.steer_rate / (c * c)) / L;
  return PlanarMotion(state, L, base_height_m, state.accel, yaw_accel);
}

std::vector<RigidBodyState> ToRigidBodyStates(const std::vector<VehicleState>& states,
                                              const VehicleParams& params, double base_height_m) {
  for (std::size_t k = 1; k < states.size(); ++k) {
    if (!(states[k].t > states[k - 1].t)) {
      throw std::invalid_argument("ToRigidBodyStates: times must strictly increase (state " +
                                  std::to_string(k) + " at t = " + detail::FormatValue(states[k].t) +
                                  " s follows t = " + detail::FormatValue(states[k - 1].t) + " s)");
    }
  }
  const double L = params.wheelbase_m;
  std::vector<RigidBodyState> bodies;
  bodies.reserve(states.size());
  for (std::size_t k = 0; k < states.size(); ++k) {
    const double accel = Derivative(states, k, [](const VehicleState& s) { return s.speed; });
    const double yaw_accel =
        Derivative(states, k, [L](const VehicleState& s) { return s.YawRate(L); });
    bodies.push_back(PlanarMotion(states[k], L, base_height_m, accel, yaw_accel));
  }
  return bodies;
}

}  // namespace svr::vehicle
