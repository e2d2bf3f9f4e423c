#pragma once

// The lidar-inertial filter's state and its IMU motion model.
//
// Frames: O the real odometry frame (gravity-aligned at initialisation, fixed to the ground),
// I the IMU's sensing frame. The nominal state is
//
//   x = [p, v, q, b_a, b_g, g]   p = p_O_I, v = v_O_I, q = R_O_I, biases in I, g in O,
//
// and the 18-D error state is dx = [dp, dv, dtheta, db_a, db_g, dg] with a local angle error:
// q_true = q * Exp(dtheta) (Sola, "Quaternion kinematics for the error-state Kalman filter",
// 2017, section 7, "local angular errors"). Gravity is kept in R^3 with a small prior; the
// filter's only constraint on its magnitude is that prior.

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::colocation {

inline constexpr int kStateDim = 18;
using ErrorVector = Eigen::Matrix<double, kStateDim, 1>;
using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;

/// Offsets of the blocks in the error state.
enum ErrorBlock : int { kPos = 0, kVel = 3, kRot = 6, kAccelBias = 9, kGyroBias = 12, kGravity = 15 };

struct NavState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< m, p_O_I
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< m/s, in O
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< R_O_I
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();   ///< m/s^2, in I
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();    ///< rad/s, in I
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.80665);  ///< m/s^2, in O

  Eigen::Isometry3d X_odom_imu() const;
};

/// x [+] dx: the error injected into the nominal state (q * Exp(dtheta)).
NavState BoxPlus(const NavState& x, const ErrorVector& dx);
/// a [-] b: the error that takes b to a (rotation part Log(q_b^-1 q_a)).
ErrorVector BoxMinus(const NavState& a, const NavState& b);

/// Continuous-time IMU noise, the parameters an Allan-variance plot gives.
struct ImuNoiseDensities {
  double accel_noise = 4e-3;       ///< m/s^2/sqrt(Hz)
  double gyro_noise = 1e-4;        ///< rad/s/sqrt(Hz)
  double accel_bias_walk = 4e-4;   ///< m/s^3/sqrt(Hz)
  double gyro_bias_walk = 2e-5;    ///< rad/s^2/sqrt(Hz)

  /// @throws std::invalid_argument naming a density that is negative or not finite.
  void Validate() const;
};

/// One IMU reading in I.
struct ImuReading {
  std::int64_t t_ns = 0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2, specific force
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s
};

/// Integrates the nominal state over dt under a constant (bias-corrected) reading:
/// q <- q Exp(w dt); the specific force is rotated at the mid-step attitude, so a constant
/// turn is integrated to second order; p <- p + v dt + a dt^2 / 2, v <- v + a dt.
void PropagateNominal(NavState& x, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro, double dt);

/// The error-state transition over the same step: dx' = F dx + noise, noise ~ N(0, Q).
/// F from the local-angle error dynamics (Sola eq. 7.46), Q from the densities:
/// velocity and angle noise density^2 dt, bias random walks walk^2 dt.
void ErrorStateTransition(const NavState& x, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro, double dt,
                          const ImuNoiseDensities& noise, StateMatrix& F, StateMatrix& Q);

}  // namespace svr::colocation
