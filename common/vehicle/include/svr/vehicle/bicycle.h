#pragma once

// Kinematic bicycle model of a car-like robot with Ackermann steering (an AgileX LIMO by
// default): the two front wheels are lumped into one virtual centre wheel with steer angle
// delta, the rear wheels into one on the rear axle, and no wheel slips sideways. Then the
// rear-axle centre moves along the body x axis and turns on the radius
//
//   R = L / tan(delta)        (L the wheelbase; curvature kappa = tan(delta) / L),
//
// so yaw_rate = v tan(delta) / L and the lateral acceleration is v * yaw_rate. Valid at the
// LIMO's speeds (<= 1 m/s, lateral acceleration <= 2.2 m/s^2 at full lock), where tyre slip
// is small; it has no tyre forces, mass or load transfer.
//
// Frames: the world frame W (x east, y north, z up, as in svr/world/world.h); the base frame B
// has its origin at the rear-axle centre (on the ground, or raised by a base height, see
// Pose3), x forward, y left, z up. VehicleState holds the planar part of X_world_base.

#include <cstdint>

#include <Eigen/Geometry>

namespace svr::vehicle {

/// Geometry and actuator limits of the vehicle. Defaults describe an AgileX LIMO in Ackermann
/// mode. Figures from AgileX: body 322 x 220 x 251 mm, wheelbase 200 mm, track 172 mm, largest
/// inner front-wheel angle 28 deg (0.48869 rad) and top speed 1 m/s, as in the LIMO product
/// sheet and the constants of its ROS driver (limo_base: wheelbase 0.2, track 0.172,
/// max_inner_angle 0.48869). Everything marked "assumption" is not published and was chosen
/// as plausible for a 4 kg robot with geared DC motors and a hobby-class steering servo.
struct VehicleParams {
  // --- Geometry -------------------------------------------------------------------------
  double wheelbase_m = 0.200;  ///< L, rear axle to front axle, > 0
  double track_m = 0.172;      ///< distance between left and right wheel centres, > 0
  double length_m = 0.322;     ///< body length (bumper to bumper), > 0
  double width_m = 0.220;      ///< body width, > 0
  double height_m = 0.251;     ///< body height, > 0 (for rendering the vehicle as a box)
  /// Body-box centre ahead of the rear axle, along base x. Assumption: the wheels sit
  /// symmetrically in the body, so the centre is half a wheelbase ahead of the rear axle.
  double footprint_center_offset_m = 0.100;

  // --- Steering -------------------------------------------------------------------------
  /// Largest bicycle (virtual centre wheel) steer angle, in (0, pi/2). The LIMO's largest inner
  /// wheel angle of 28 deg puts the rear-axle centre on R = L / tan(28 deg) + track/2 = 0.4621 m,
  /// which is a centre-wheel angle of atan(L / R) = 0.4084 rad (23.4 deg). (The outer wheel
  /// is then at atan(L / (R + track/2)) = 0.350 rad.)
  double max_steer_rad = 0.4084;
  /// Largest rate of change of the steer angle, > 0. Assumption: a hobby-class servo sweeps
  /// lock to lock (0.82 rad) in about 0.27 s.
  double max_steer_rate_rad_s = 3.0;

  // --- Longitudinal ---------------------------------------------------------------------
  double max_speed_m_s = 1.0;  ///< forward speed limit, > 0 (LIMO product sheet: 1 m/s)
  bool allow_reverse = false;  ///< whether ActuatorCommand::reverse may drive backwards
  double max_reverse_speed_m_s = 0.5;  ///< reverse speed limit, > 0; assumption
  /// Acceleration at full throttle, before resistance, > rolling_resistance_m_s2. Assumption:
  /// 0 to 1 m/s in a little over a second.
  double max_accel_m_s2 = 1.0;
  double max_brake_decel_m_s2 = 2.0;     ///< deceleration at full brake, > 0; assumption
  /// Constant deceleration opposing motion (rolling resistance and gear friction), >= 0. It
  /// also holds a stopped vehicle like static friction. Assumption: coasting from 1 m/s stops
  /// in about 3 s together with the drag below.
  double rolling_resistance_m_s2 = 0.2;
  double drag_per_s = 0.1;  ///< deceleration proportional to speed, drag_per_s * |v|, >= 0; assumption

  // --- Integration ----------------------------------------------------------------------
  /// Longest sub-step of BicycleModel::Step, in (0, 0.1]. Pose arcs are exact within a
  /// sub-step whatever its length; the sub-step only bounds the error of the speed-dependent
  /// drag (explicit within a sub-step) and of a changing steer angle (midpoint curvature).
  /// 5 ms keeps both far below the noise of any sensor model at LIMO speeds.
  double max_substep_s = 0.005;

  /// Checks every field (finite, in its range) and the derived requirement that full throttle
  /// overcomes rolling resistance.
  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;

  /// Radius of the tightest turn of the rear-axle centre, L / tan(max_steer_rad), m.
  double MinTurningRadius() const;
};

/// The planar state of the vehicle: the rear-axle centre (the base-frame origin) in the world,
/// its heading and speed, and the steer angle.
struct VehicleState {
  double x = 0;      ///< m, rear-axle centre in W
  double y = 0;      ///< m, rear-axle centre in W
  double yaw = 0;    ///< rad, heading of base x from W x, counter-clockwise; Step wraps it to [-pi, pi]
  double speed = 0;  ///< m/s along base x; negative when reversing
  double steer = 0;  ///< rad, bicycle steer angle; positive turns left (counter-clockwise)
  double t = 0;      ///< s, simulation time
  /// Mean d(speed)/dt over the Step that produced this state, m/s^2 (0 for a state made by hand).
  double accel = 0;
  /// Mean d(steer)/dt over the Step that produced this state, rad/s (0 for a state made by hand).
  double steer_rate = 0;
  /// Running count of Step calls whose command had an out-of-range field that was clamped (or
  /// asked for reverse when VehicleParams::allow_reverse is false). Each Step copies it from
  /// its input state and adds one when it clamped something.
  std::uint64_t clamped_commands = 0;

  /// Path curvature tan(steer) / L, 1/m (positive turning left).
  double Curvature(double wheelbase_m) const;
  /// d(yaw)/dt = speed * tan(steer) / L, rad/s.
  double YawRate(double wheelbase_m) const;
  /// Centripetal acceleration of the rear-axle centre along base y, speed * YawRate, m/s^2.
  double LateralAccel(double wheelbase_m) const;
  /// Acceleration along base x, m/s^2 (the stored mean over the last Step).
  double LongitudinalAccel() const { return accel; }
};

/// What a driver (policy, joystick, expert) asks of the vehicle, in CARLA's normalized form.
struct ActuatorCommand {
  double steer = 0;     ///< [-1, 1], fraction of max_steer_rad; positive turns left
  double throttle = 0;  ///< [0, 1], fraction of max_accel_m_s2
  double brake = 0;     ///< [0, 1], fraction of max_brake_decel_m_s2
  bool reverse = false;  ///< reverse gear: throttle accelerates backwards (needs allow_reverse)
};

/// The kinematic bicycle with actuator dynamics. Stateless and deterministic: the same inputs
/// give bit-identical outputs.
///
/// Per sub-step h <= max_substep_s (dt split into equal sub-steps):
///  1. steer moves toward steer * max_steer_rad by at most max_steer_rate_rad_s * h;
///  2. longitudinal acceleration a = drive - sign(v) * (brake * max_brake_decel + rolling
///     + drag * |v|), drive = +-throttle * max_accel (sign by gear), held constant over the
///     sub-step and integrated exactly in closed form, with two events: a vehicle that
///     decelerates to zero stops there (braking and resistance never reverse it; at rest they
///     act like static friction, holding it while |drive| <= brake * max_brake + rolling), and
///     a vehicle that reaches its speed limit stays at the limit;
///  3. the pose moves along the circular arc of curvature tan(steer_mid) / L by the distance
///     travelled (steer_mid the sub-step's mean steer), exactly in closed form.
/// With a constant steer angle the path is therefore exactly a circle of radius L / tan(steer),
/// whatever the speed profile or dt.
class BicycleModel {
 public:
  /// @throws std::invalid_argument if params.Validate() does.
  explicit BicycleModel(const VehicleParams& params);

  const VehicleParams& params() const { return params_; }

  /// The state dt seconds after `state` under `command` (t advanced by dt).
  ///
  /// Finite out-of-range command fields are clamped to their ranges (a reverse request with
  /// allow_reverse false is ignored: no drive), and the returned clamped_commands counts it.
  /// A state beyond the limits (|steer| > max_steer_rad, speed above its limit, negative speed
  /// with reverse not allowed) is first clamped to them silently: states come from this model
  /// or from a scenario file, which is validated where it is loaded.
  /// @throws std::invalid_argument if dt is not finite and > 0, a command field is NaN or
  ///         infinite, or a state field is not finite; the message names the field and value.
  VehicleState Step(const VehicleState& state, const ActuatorCommand& command, double dt) const;

 private:
  VehicleParams params_;
};

/// X_world_base: the base frame at the rear-axle centre raised base_height_m above the ground
/// (z up), rotated by yaw about z. Use base_height_m = 0 for the ground-contact frame.
Eigen::Isometry3d Pose3(const VehicleState& state, double base_height_m);

}  // namespace svr::vehicle
