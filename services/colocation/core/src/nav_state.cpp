#include "svr/colocation/nav_state.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "svr/geometry/so3.h"

namespace svr::colocation {

using geometry::ExpQuaternion;
using geometry::ExpSO3;
using geometry::Hat;

Eigen::Isometry3d NavState::X_odom_imu() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = p;
  return X;
}

NavState BoxPlus(const NavState& x, const ErrorVector& dx) {
  NavState out = x;
  out.p += dx.segment<3>(kPos);
  out.v += dx.segment<3>(kVel);
  out.q = (x.q * ExpQuaternion(dx.segment<3>(kRot))).normalized();
  out.accel_bias += dx.segment<3>(kAccelBias);
  out.gyro_bias += dx.segment<3>(kGyroBias);
  out.gravity += dx.segment<3>(kGravity);
  return out;
}

ErrorVector BoxMinus(const NavState& a, const NavState& b) {
  ErrorVector d;
  d.segment<3>(kPos) = a.p - b.p;
  d.segment<3>(kVel) = a.v - b.v;
  d.segment<3>(kRot) = geometry::LogQuaternion(b.q.conjugate() * a.q);
  d.segment<3>(kAccelBias) = a.accel_bias - b.accel_bias;
  d.segment<3>(kGyroBias) = a.gyro_bias - b.gyro_bias;
  d.segment<3>(kGravity) = a.gravity - b.gravity;
  return d;
}

void ImuNoiseDensities::Validate() const {
  const auto check = [](double value, const char* name) {
    if (!std::isfinite(value) || value < 0) {
      throw std::invalid_argument(std::string("imu noise: ") + name + " must be finite and >= 0, got " +
                                  std::to_string(value));
    }
  };
  check(accel_noise, "accel_noise");
  check(gyro_noise, "gyro_noise");
  check(accel_bias_walk, "accel_bias_walk");
  check(gyro_bias_walk, "gyro_bias_walk");
}

void PropagateNominal(NavState& x, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro, double dt) {
  const Eigen::Vector3d w = gyro - x.gyro_bias;
  const Eigen::Vector3d f = accel - x.accel_bias;
  const Eigen::Quaterniond q_mid = x.q * ExpQuaternion(0.5 * dt * w);
  const Eigen::Vector3d a_odom = q_mid * f + x.gravity;
  x.p += x.v * dt + 0.5 * a_odom * dt * dt;
  x.v += a_odom * dt;
  x.q = (x.q * ExpQuaternion(w * dt)).normalized();
}

void ErrorStateTransition(const NavState& x, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro, double dt,
                          const ImuNoiseDensities& noise, StateMatrix& F, StateMatrix& Q) {
  // Differentiates PropagateNominal exactly to first order in the error, its dt^2 terms
  // included, so F matches numerical differentiation of the discrete step.
  const Eigen::Vector3d w = gyro - x.gyro_bias;
  const Eigen::Vector3d f = accel - x.accel_bias;
  const Eigen::Matrix3d R = x.q.toRotationMatrix();
  const Eigen::Matrix3d R_mid = R * ExpSO3(0.5 * dt * w);
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  // Partial derivatives of the odometry-frame acceleration a = R Exp(w dt / 2) f + g.
  const Eigen::Matrix3d da_dtheta = -R * Hat(ExpSO3(0.5 * dt * w) * f);
  const Eigen::Matrix3d da_daccel_bias = -R_mid;
  const Eigen::Matrix3d da_dgyro_bias = R_mid * Hat(f) * geometry::RightJacobianSO3(0.5 * dt * w) * (0.5 * dt);
  F.setIdentity();
  F.block<3, 3>(kPos, kVel) = I3 * dt;
  F.block<3, 3>(kPos, kRot) = 0.5 * dt * dt * da_dtheta;
  F.block<3, 3>(kPos, kAccelBias) = 0.5 * dt * dt * da_daccel_bias;
  F.block<3, 3>(kPos, kGyroBias) = 0.5 * dt * dt * da_dgyro_bias;
  F.block<3, 3>(kPos, kGravity) = 0.5 * dt * dt * I3;
  F.block<3, 3>(kVel, kRot) = dt * da_dtheta;
  F.block<3, 3>(kVel, kAccelBias) = dt * da_daccel_bias;
  F.block<3, 3>(kVel, kGyroBias) = dt * da_dgyro_bias;
  F.block<3, 3>(kVel, kGravity) = I3 * dt;
  F.block<3, 3>(kRot, kRot) = ExpSO3(w * dt).transpose();
  F.block<3, 3>(kRot, kGyroBias) = -geometry::RightJacobianSO3(w * dt) * dt;
  Q.setZero();
  Q.block<3, 3>(kVel, kVel) = I3 * noise.accel_noise * noise.accel_noise * dt;
  Q.block<3, 3>(kRot, kRot) = I3 * noise.gyro_noise * noise.gyro_noise * dt;
  Q.block<3, 3>(kAccelBias, kAccelBias) = I3 * noise.accel_bias_walk * noise.accel_bias_walk * dt;
  Q.block<3, 3>(kGyroBias, kGyroBias) = I3 * noise.gyro_bias_walk * noise.gyro_bias_walk * dt;
}

}  // namespace svr::colocation
