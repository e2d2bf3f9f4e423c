#pragma once

// A strapdown IMU's measurements from the true motion of the body that carries it:
// accelerometer (specific force) and gyroscope, each with white noise and a bias that drifts
// as a random walk, as in the continuous-time model Kalibr and most VIO/LIO filters use
// (noise density sigma [unit/sqrt(Hz)], bias random walk sigma_b [unit/s/sqrt(Hz)]).
//
// Frames: W world (z up), B the vehicle base (rear-axle centre, x forward, z up; see
// bicycle.h), I the IMU's sensing frame, mounted at X_base_imu.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/normal_sampler.h"

namespace svr::vehicle {

/// Standard gravity, m/s^2 (the CGPM value; the local value differs by < 0.3 %).
inline constexpr double kStandardGravity = 9.80665;

/// The true motion of the base frame B, the input of the sensor models.
struct RigidBodyState {
  double t = 0;                                                   ///< s
  Eigen::Vector3d p_world_base = Eigen::Vector3d::Zero();         ///< m, B's origin in W
  Eigen::Quaterniond q_world_base = Eigen::Quaterniond::Identity();  ///< R_world_base, unit
  Eigen::Vector3d v_world_base = Eigen::Vector3d::Zero();         ///< m/s, of B's origin, in W
  /// m/s^2, of B's origin in W: the kinematic acceleration, without gravity.
  Eigen::Vector3d a_world_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_base = Eigen::Vector3d::Zero();  ///< rad/s, of B relative to W, in B
  Eigen::Vector3d alpha_base = Eigen::Vector3d::Zero();  ///< rad/s^2, d(omega_base)/dt, in B
};

/// Noise parameters of an IMU (per axis, the same on all three) and its seed.
struct ImuNoise {
  double accel_noise_density = 0;      ///< m/s^2/sqrt(Hz), >= 0
  double accel_bias_random_walk = 0;   ///< m/s^3/sqrt(Hz), >= 0
  double gyro_noise_density = 0;       ///< rad/s/sqrt(Hz), >= 0
  double gyro_bias_random_walk = 0;    ///< rad/s^2/sqrt(Hz), >= 0
  Eigen::Vector3d initial_accel_bias = Eigen::Vector3d::Zero();  ///< m/s^2, in I
  Eigen::Vector3d initial_gyro_bias = Eigen::Vector3d::Zero();   ///< rad/s, in I
  std::uint64_t seed = 1;  ///< one seed, one noise sequence

  /// No noise and no bias: the ideal sensor.
  static ImuNoise Ideal();

  /// A consumer-grade MEMS IMU of the kind small robots such as the LIMO carry (which part the
  /// LIMO uses is not assumed here). Noise densities from the InvenSense MPU-6050 datasheet:
  /// accelerometer 400 ug/sqrt(Hz) = 3.92e-3 m/s^2/sqrt(Hz), gyroscope 0.005 deg/s/sqrt(Hz) =
  /// 8.73e-5 rad/s/sqrt(Hz). Assumptions (datasheets do not give them): bias random walks
  /// 4e-4 m/s^3/sqrt(Hz) and 2e-5 rad/s^2/sqrt(Hz), typical Allan-variance figures for this
  /// class (the biases drift by ~3e-3 m/s^2 and ~1.5e-4 rad/s per minute, 1 sigma), and
  /// initial biases of a few 1e-2 m/s^2 and 1e-3 rad/s, what remains after a start-up
  /// calibration.
  static ImuNoise ConsumerMems();

  /// @throws std::invalid_argument naming the field if a density or random walk is negative or
  ///         not finite, or an initial bias is not finite.
  void Validate() const;
};

/// Configuration of an ImuModel.
struct ImuModelConfig {
  ImuNoise noise = ImuNoise::ConsumerMems();
  /// Mounting of the IMU on the base: X_base_imu, p_base_imu the lever arm. Identity: at the
  /// rear-axle centre (at the height of the RigidBodyState's base frame), axes aligned.
  Eigen::Isometry3d X_base_imu = Eigen::Isometry3d::Identity();
  double gravity_m_s2 = kStandardGravity;  ///< magnitude of g = (0, 0, -gravity) in W, > 0

  /// @throws std::invalid_argument as ImuNoise::Validate, or if X_base_imu's translation is not
  ///         finite or its linear part is not a rotation within kRotationTolerance, or gravity
  ///         is not finite and > 0.
  void Validate() const;
};

/// Largest |R^T R - I| entry and |det R - 1| accepted for a mounting rotation. Rotations built
/// by Eigen from angles or quaternions are orthonormal to ~1e-15; 1e-9 still rejects a scaled
/// or sheared matrix while accepting rotations printed with 10 significant digits.
inline constexpr double kRotationTolerance = 1e-9;

/// One IMU reading, in the IMU frame I.
struct ImuSample {
  double t = 0;                                     ///< s, the truth's time
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2, specific force f_imu measured
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s, angular rate measured
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< m/s^2, the true bias in `accel`
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< rad/s, the true bias in `gyro`
};

/// The noise-free reading of an IMU mounted at X_base_imu on a body moving as `truth`:
///
///   p  = p_base_imu (lever arm, in B)
///   a_imu_world = a_world_base + R_world_base (alpha x p + omega x (omega x p))
///                 (tangential and centripetal terms of a point fixed on a rotating body)
///   accel = R_imu_world (a_imu_world - g),  g = (0, 0, -gravity_m_s2)
///   gyro  = R_imu_base omega_base
///
/// At rest and level it reads accel = (0, 0, +gravity): the support force, not gravity.
/// Biases are zero. truth.q_world_base is normalized first.
ImuSample IdealImuReading(const RigidBodyState& truth, const Eigen::Isometry3d& X_base_imu,
                          double gravity_m_s2 = kStandardGravity);

/// A seeded IMU: each Measure adds bias and white noise to the ideal reading and advances the
/// bias random walks. The same config (seed included) and the same inputs give a bit-identical
/// sequence of samples (see NormalSampler for the platform caveat).
class ImuModel {
 public:
  /// @throws std::invalid_argument if config.Validate() does.
  explicit ImuModel(const ImuModelConfig& config);

  /// The reading for `truth`, dt the sampling interval (1 / rate), s:
  ///
  ///   accel = ideal.accel + b_a + n_a,  n_a ~ N(0, (accel_noise_density / sqrt(dt))^2 I)
  ///   gyro  = ideal.gyro  + b_g + n_g,  n_g ~ N(0, (gyro_noise_density / sqrt(dt))^2 I)
  ///
  /// with the biases b_a, b_g current before the call; afterwards each bias takes one random
  /// walk step b += N(0, (random_walk * sqrt(dt))^2 I). So the first sample carries exactly the
  /// initial biases. Twelve normals are drawn per call whatever the noise levels, in the order
  /// n_a, n_g, walk of b_a, walk of b_g, so the noise sequence does not depend on them.
  /// @throws std::invalid_argument if dt is not finite and > 0, or a field of truth is not
  ///         finite, or its quaternion is zero.
  ImuSample Measure(const RigidBodyState& truth, double dt);

  /// The biases the next Measure will use, in I.
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }

  const ImuModelConfig& config() const { return config_; }

 private:
  ImuModelConfig config_;
  NormalSampler normal_;
  Eigen::Vector3d accel_bias_;
  Eigen::Vector3d gyro_bias_;
};

/// The rigid-body motion of the base frame of a vehicle in `state`, from the bicycle model's
/// kinematics: position (x, y, base_height_m), heading yaw, velocity speed along base x,
/// omega_base = (0, 0, yaw_rate) with yaw_rate = speed tan(steer) / L, acceleration in base
/// (accel, speed * yaw_rate, 0) (the rear-axle centre has no side slip), and
/// alpha_base z = d(yaw_rate)/dt = (accel tan(steer) + speed steer_rate / cos^2(steer)) / L
/// from the state's stored accel and steer_rate (the means over the Step that produced it).
/// Flat ground: no roll, pitch or vertical motion.
RigidBodyState ToRigidBodyState(const VehicleState& state, const VehicleParams& params,
                                double base_height_m);

/// The same for a trajectory sampled at strictly increasing times, with the time derivatives
/// taken by finite differences of the sequence instead of the stored means: d(speed)/dt and
/// d(yaw_rate)/dt by central differences (one-sided at the two ends; zero for a single state),
/// yaw_rate = speed tan(steer) / L from each state, lateral acceleration speed * yaw_rate.
/// @throws std::invalid_argument if the times do not strictly increase.
std::vector<RigidBodyState> ToRigidBodyStates(const std::vector<VehicleState>& states,
                                              const VehicleParams& params, double base_height_m);

}  // namespace svr::vehicle
