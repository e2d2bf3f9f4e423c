#pragma once

// Rotation-group helpers for estimators: the hat map, the exponential and logarithm of SO(3)
// as rotation vectors, and the right Jacobian. Conventions follow Sola, "Quaternion kinematics
// for the error-state Kalman filter" (2017): a local (body) perturbation is R * Exp(dtheta).

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::geometry {

/// [v]x: Hat(a) * b == a.cross(b).
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// The rotation by angle |phi| about phi / |phi| (Rodrigues; exact near zero by Taylor terms).
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = Hat(phi);
  if (angle < 1e-8) return Eigen::Matrix3d::Identity() + K + 0.5 * K * K;
  return Eigen::Matrix3d::Identity() + std::sin(angle) / angle * K +
         (1 - std::cos(angle)) / (angle * angle) * K * K;
}

/// Quaternion of ExpSO3(phi).
inline Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-8) {
    Eigen::Quaterniond q(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

/// The rotation vector of R, angle in [0, pi].
inline Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

inline Eigen::Vector3d LogQuaternion(const Eigen::Quaterniond& q) { return LogSO3(q.toRotationMatrix()); }

/// Right Jacobian of SO(3): Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d).
inline Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const Eigen::Matrix3d K = Hat(phi);
  if (angle < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * K + K * K / 6.0;
  const double a2 = angle * angle;
  return Eigen::Matrix3d::Identity() - (1 - std::cos(angle)) / a2 * K + (angle - std::sin(angle)) / (a2 * angle) * K * K;
}

/// Yaw (rad, about z) of a rotation whose x axis is not vertical.
inline double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

}  // namespace svr::geometry
