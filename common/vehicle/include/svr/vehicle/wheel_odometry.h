#pragma once

// Wheel odometry of a car-like robot: the speed its motor encoders report and the yaw rate
// computed from speed and steering angle (as the LIMO's ROS driver does in Ackermann mode),
// with wheel slip and measurement noise; and dead reckoning from those readings.

#include <cstdint>

#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/normal_sampler.h"

namespace svr::vehicle {

/// Noise of the odometry readings. Defaults are assumptions for a small geared robot on a hard
/// floor: 2 % speed slip, 3 % yaw-rate slip (understeer and scrub of the wheels in turns),
/// 5 mm/s and 0.01 rad/s of encoder quantization and timing jitter.
struct WheelOdometryConfig {
  /// Systematic speed scale error (wheel radius off by this fraction), in (-1, 1); 0 = calibrated.
  double speed_scale_error = 0.0;
  double speed_slip_std = 0.02;            ///< multiplicative speed noise (fraction), >= 0
  double speed_noise_std_m_s = 0.005;      ///< additive speed noise, m/s, >= 0
  double yaw_rate_slip_std = 0.03;         ///< multiplicative yaw-rate noise (fraction), >= 0
  double yaw_rate_noise_std_rad_s = 0.01;  ///< additive yaw-rate noise, rad/s, >= 0
  /// A stopped vehicle's encoders do not tick: at speed exactly 0 both readings are exactly 0.
  bool zero_at_rest = true;
  std::uint64_t seed = 2;

  /// @throws std::invalid_argument naming the field if a value is out of its range.
  void Validate() const;
};

/// One odometry reading, in the base frame.
struct WheelOdometrySample {
  double t = 0;              ///< s, the truth's time
  double speed_m_s = 0;      ///< along base x, signed
  double yaw_rate_rad_s = 0;  ///< about base z
};

/// A seeded wheel-odometry sensor. For a true state with speed v and yaw rate
/// w = v tan(steer) / L:
///
///   speed    = v (1 + speed_scale_error) (1 + speed_slip_std n1) + speed_noise_std n2
///   yaw_rate = w (1 + yaw_rate_slip_std n3) + yaw_rate_noise_std n4
///
/// with n1..n4 fresh N(0, 1) draws each call (always four, in this order). Slip is white here,
/// sample to sample; the same seed and inputs give a bit-identical sequence.
class WheelOdometry {
 public:
  /// @throws std::invalid_argument if config.Validate() does, or wheelbase_m is not > 0.
  WheelOdometry(const WheelOdometryConfig& config, double wheelbase_m);

  /// The reading for the true state.
  /// @throws std::invalid_argument if the state's speed, steer or t is not finite.
  WheelOdometrySample Measure(const VehicleState& truth);

  const WheelOdometryConfig& config() const { return config_; }

 private:
  WheelOdometryConfig config_;
  double wheelbase_m_;
  NormalSampler normal_;
};

/// A planar pose X_odom_base: position and heading of the base in the odometry frame.
struct PlanarPose {
  double x = 0;    ///< m
  double y = 0;    ///< m
  double yaw = 0;  ///< rad, wrapped to [-pi, pi]
};

/// The pose after moving for dt at constant speed and yaw rate: exactly along the arc of
/// curvature yaw_rate / speed (a straight line for yaw rate 0, a turn in place for speed 0).
PlanarPose IntegrateArc(const PlanarPose& pose, double speed_m_s, double yaw_rate_rad_s, double dt);

/// Dead reckoning from a stream of odometry samples: between consecutive samples it moves on
/// the arc of their mean speed and mean yaw rate (trapezoidal rule, second order in the
/// interval), so readings of a steady turn reproduce the circle exactly.
class DeadReckoner {
 public:
  explicit DeadReckoner(const PlanarPose& start = {}) : pose_(start) {}

  /// Integrates from the previous sample's time to sample.t; the first call only records it.
  /// @throws std::invalid_argument if sample.t is not after the previous sample's time, or a
  ///         field is not finite.
  void Update(const WheelOdometrySample& sample);

  const PlanarPose& pose() const { return pose_; }

 private:
  PlanarPose pose_;
  WheelOdometrySample last_;
  bool has_last_ = false;
};

}  // namespace svr::vehicle
