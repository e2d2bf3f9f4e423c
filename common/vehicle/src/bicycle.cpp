#include "svr/vehicle/bicycle.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "arc.h"
#include "validation.h"

namespace svr::vehicle {

namespace {

using detail::RequireFinite;
using detail::RequireInRange;
using detail::RequireNonNegative;
using detail::RequirePositive;

/// Longest dt Step accepts. A simulation steps in milliseconds; beyond 10 s a caller has
/// almost certainly passed a time stamp or nanoseconds instead of a duration.
constexpr double kMaxStepDuration_s = 10.0;

struct SpeedAdvance {
  double speed;     // m/s at the end of the sub-step
  double distance;  // m travelled (signed) during the sub-step
};

// One sub-step of the longitudinal dynamics, BicycleModel's step 2: the acceleration is held
// at its value for the current speed and integrated exactly, with the stop-at-zero and
// speed-limit events. At most three phases: decelerate to a stop, start from rest, reach a
// limit.
SpeedAdvance AdvanceSpeed(double v, double h, double drive, double resist, double drag,
                          double v_min, double v_max) {
  double remaining = h;
  double distance = 0;
  for (int phase = 0; phase < 3 && remaining > 0; ++phase) {
    double a;
    if (v == 0) {
      if (std::abs(drive) <= resist) break;  // held at rest, like static friction
      a = drive - std::copysign(resist, drive);
    } else {
      a = drive - std::copysign(resist + drag * std::abs(v), v);
    }
    if (v != 0 && a * v < 0) {
      const double t_stop = -v / a;
      if (t_stop <= remaining) {  // stops within the sub-step and stays stopped this phase
        distance += 0.5 * v * t_stop;
        v = 0;
        remaining -= t_stop;
        continue;
      }
    }
    const double v_end = v + a * remaining;
    if (v_end > v_max || v_end < v_min) {
      const double limit = v_end > v_max ? v_max : v_min;
      const double t_limit = std::clamp((limit - v) / a, 0.0, remaining);
      distance += 0.5 * (v + limit) * t_limit + limit * (remaining - t_limit);
      v = limit;
      break;
    }
    distance += v * remaining + 0.5 * a * remaining * remaining;
    v = v_end;
    break;
  }
  return {v, distance};
}

}  // namespace

void VehicleParams::Validate() const {
  const char* s = "VehicleParams";
  RequirePositive(s, "wheelbase_m", wheelbase_m);
  RequirePositive(s, "track_m", track_m);
  RequirePositive(s, "length_m", length_m);
  RequirePositive(s, "width_m", width_m);
  RequirePositive(s, "height_m", height_m);
  RequireFinite(s, "footprint_center_offset_m", footprint_center_offset_m);
  RequireInRange(s, "max_steer_rad", max_steer_rad, 0.0, detail::kPi / 2, false, false);
  RequirePositive(s, "max_steer_rate_rad_s", max_steer_rate_rad_s);
  RequirePositive(s, "max_speed_m_s", max_speed_m_s);
  RequirePositive(s, "max_reverse_speed_m_s", max_reverse_speed_m_s);
  RequirePositive(s, "max_accel_m_s2", max_accel_m_s2);
  RequirePositive(s, "max_brake_decel_m_s2", max_brake_decel_m_s2);
  RequireNonNegative(s, "rolling_resistance_m_s2", rolling_resistance_m_s2);
  RequireNonNegative(s, "drag_per_s", drag_per_s);
  RequireInRange(s, "max_substep_s", max_substep_s, 0.0, 0.1, false, true);
  if (!(max_accel_m_s2 > rolling_resistance_m_s2)) {
    std::ostringstream os;
    os << "VehicleParams: max_accel_m_s2 (" << max_accel_m_s2
       << ") must exceed rolling_resistance_m_s2 (" << rolling_resistance_m_s2
       << "), else full throttle cannot move the vehicle";
    throw std::invalid_argument(os.str());
  }
}

double VehicleParams::MinTurningRadius() const { return wheelbase_m / std::tan(max_steer_rad); }

double VehicleState::Curvature(double wheelbase_m) const { return std::tan(steer) / wheelbase_m; }

double VehicleState::YawRate(double wheelbase_m) const { return speed * Curvature(wheelbase_m); }

double VehicleState::LateralAccel(double wheelbase_m) const {
  return speed * YawRate(wheelbase_m);
}

BicycleModel::BicycleModel(const VehicleParams& params) : params_(params) { params_.Validate(); }

VehicleState BicycleModel::Step(const VehicleState& state, const ActuatorCommand& command,
                                double dt) const {
  RequireInRange("BicycleModel::Step", "dt", dt, 0.0, kMaxStepDuration_s, false, true);
  RequireFinite("ActuatorCommand", "steer", command.steer);
  RequireFinite("ActuatorCommand", "throttle", command.throttle);
  RequireFinite("ActuatorCommand", "brake", command.brake);
  RequireFinite("VehicleState", "x", state.x);
  RequireFinite("VehicleState", "y", state.y);
  RequireFinite("VehicleState", "yaw", state.yaw);
  RequireFinite("VehicleState", "speed", state.speed);
  RequireFinite("VehicleState", "steer", state.steer);
  RequireFinite("VehicleState", "t", state.t);

  const VehicleParams& p = params_;
  bool clamped = false;
  const auto clamp_command = [&clamped](double value, double lo, double hi) {
    const double c = std::clamp(value, lo, hi);
    if (c != value) clamped = true;
    return c;
  };
  const double steer_command = clamp_command(command.steer, -1.0, 1.0);
  double throttle = clamp_command(command.throttle, 0.0, 1.0);
  const double brake = clamp_command(command.brake, 0.0, 1.0);
  if (command.reverse && !p.allow_reverse) {
    clamped = true;
    throttle = 0;
  }

  const double v_min = p.allow_reverse ? -p.max_reverse_speed_m_s : 0.0;
  const double v_max = p.max_speed_m_s;
  const double drive = (command.reverse ? -1.0 : 1.0) * throttle * p.max_accel_m_s2;
  const double resist = brake * p.max_brake_decel_m_s2 + p.rolling_resistance_m_s2;
  const double steer_target = steer_command * p.max_steer_rad;

  double x = state.x;
  double y = state.y;
  double yaw = state.yaw;
  double v = std::clamp(state.speed, v_min, v_max);
  double steer = std::clamp(state.steer, -p.max_steer_rad, p.max_steer_rad);

  const int substeps = std::max(1, static_cast<int>(std::ceil(dt / p.max_substep_s)));
  const double h = dt / substeps;
  const double max_steer_change = p.max_steer_rate_rad_s * h;
  for (int i = 0; i < substeps; ++i) {
    // 1. Rate-limited steering; lands exactly on the target once within reach.
    const double steer_before = steer;
    const double error = steer_target - steer;
    steer = std::abs(error) <= max_steer_change ? steer_target
                                                : steer + std::copysign(max_steer_change, error);
    // 2. Longitudinal dynamics, exact for the sub-step's acceleration.
    const SpeedAdvance advance =
        AdvanceSpeed(v, h, drive, resist, p.drag_per_s, v_min, v_max);
    // 3. The arc of the mean steer angle (exactly the steady steer when it does not change).
    const double curvature = std::tan(0.5 * (steer_before + steer)) / p.wheelbase_m;
    detail::AdvanceOnArc(advance.distance, curvature * advance.distance, x, y, yaw);
    v = advance.speed;
  }

  VehicleState next;
  next.x = x;
  next.y = y;
  next.yaw = detail::WrapAngle(yaw);
  next.speed = v;
  next.steer = steer;
  next.t = state.t + dt;
  next.accel = (v - state.speed) / dt;
  next.steer_rate = (steer - state.steer) / dt;
  next.clamped_commands = state.clamped_commands + (clamped ? 1 : 0);
  return next;
}

Eigen::Isometry3d Pose3(const VehicleState& state, double base_height_m) {
  Eigen::Isometry3d X_world_base = Eigen::Isometry3d::Identity();
  X_world_base.linear() = Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_world_base.translation() = Eigen::Vector3d(state.x, state.y, base_height_m);
  return X_world_base;
}

}  // namespace svr::vehicle
