#pragma once

// A time-stamped pose of the vehicle's base frame with its twist: what colocation publishes
// as /svr/coloc/virtual_odom and what the virtual world renders from.
//
// Frames: V is the virtual world frame (the twin's world frame W, x east, y north, z up);
// B is the vehicle's base frame at the rear-axle centre, x forward, y left, z up, as in
// svr/vehicle/bicycle.h. Both velocities are expressed in V (not in B as nav_msgs/Odometry's
// twist is: the node rotates them by R_virtual_base when it converts a message).

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::virtual_world {

/// A pose coordinate farther than this from the origin is a fault, not a place, m: a world
/// spans a few hundred metres, and the ray tracer cannot start a ray beyond about 1e18.
inline constexpr double kMaxPoseCoordinateM = 1e6;
/// A linear (m/s) or angular (rad/s) rate above this is a fault: extrapolating it would carry
/// the pose beyond any world.
inline constexpr double kMaxPoseRate = 1e3;

/// Whether @p position, @p velocity and @p angular_velocity are finite and within the bounds
/// above.
inline bool WithinPoseBounds(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                             const Eigen::Vector3d& angular_velocity) {
  // Written so that a NaN fails every comparison.
  return position.cwiseAbs().maxCoeff() <= kMaxPoseCoordinateM && velocity.norm() <= kMaxPoseRate &&
         angular_velocity.norm() <= kMaxPoseRate;
}

struct PoseSample {
  std::int64_t t_ns = 0;                                         ///< stamp, ns (any epoch, one clock)
  Eigen::Vector3d p_virtual_base = Eigen::Vector3d::Zero();      ///< m, origin of B in V
  Eigen::Quaterniond q_virtual_base = Eigen::Quaterniond::Identity();  ///< unit, R_virtual_base
  Eigen::Vector3d v_virtual_base = Eigen::Vector3d::Zero();      ///< m/s, velocity of B's origin, in V
  Eigen::Vector3d w_virtual_base = Eigen::Vector3d::Zero();      ///< rad/s, angular velocity of B, in V

  /// X_virtual_base as an isometry.
  Eigen::Isometry3d X_virtual_base() const;

  /// Yaw of B's x axis about V's z (rad, in [-pi, pi]): the planar heading.
  double Yaw() const;

  /// A sample at rest at @p X_virtual_base (zero twist); the rotation is taken as is.
  static PoseSample AtRest(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base);
};

}  // namespace svr::virtual_world
