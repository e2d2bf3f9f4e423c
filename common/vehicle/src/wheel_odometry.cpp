#include "svr/vehicle/wheel_odometry.h"

#include <stdexcept>

#include "arc.h"
#include "validation.h"

namespace svr::vehicle {

using detail::RequireFinite;
using detail::RequireInRange;
using detail::RequireNonNegative;

void WheelOdometryConfig::Validate() const {
  const char* s = "WheelOdometryConfig";
  RequireInRange(s, "speed_scale_error", speed_scale_error, -1.0, 1.0, false, false);
  RequireNonNegative(s, "speed_slip_std", speed_slip_std);
  RequireNonNegative(s, "speed_noise_std_m_s", speed_noise_std_m_s);
  RequireNonNegative(s, "yaw_rate_slip_std", yaw_rate_slip_std);
  RequireNonNegative(s, "yaw_rate_noise_std_rad_s", yaw_rate_noise_std_rad_s);
}

WheelOdometry::WheelOdometry(const WheelOdometryConfig& config, double wheelbase_m)
    : config_(config), wheelbase_m_(wheelbase_m), normal_(config.seed) {
  config_.Validate();
  detail::RequirePositive("WheelOdometry", "wheelbase_m", wheelbase_m);
}

WheelOdometrySample WheelOdometry::Measure(const VehicleState& truth) {
  RequireFinite("VehicleState", "speed", truth.speed);
  RequireFinite("VehicleState", "steer", truth.steer);
  RequireFinite("VehicleState", "t", truth.t);
  const double n1 = normal_.Normal();
  const double n2 = normal_.Normal();
  const double n3 = normal_.Normal();
  const double n4 = normal_.Normal();

  WheelOdometrySample sample;
  sample.t = truth.t;
  if (config_.zero_at_rest && truth.speed == 0) return sample;
  const WheelOdometryConfig& c = config_;
  sample.speed_m_s = truth.speed * (1 + c.speed_scale_error) * (1 + c.speed_slip_std * n1) +
                     c.speed_noise_std_m_s * n2;
  sample.yaw_rate_rad_s =
      truth.YawRate(wheelbase_m_) * (1 + c.yaw_rate_slip_std * n3) + c.yaw_rate_noise_std_rad_s * n4;
  return sample;
}

PlanarPose IntegrateArc(const PlanarPose& pose, double speed_m_s, double yaw_rate_rad_s, double dt) {
  PlanarPose next = pose;
  detail::AdvanceOnArc(speed_m_s * dt, yaw_rate_rad_s * dt, next.x, next.y, next.yaw);
  next.yaw = detail::WrapAngle(next.yaw);
  return next;
}

void DeadReckoner::Update(const WheelOdometrySample& sample) {
  RequireFinite("WheelOdometrySample", "t", sample.t);
  RequireFinite("WheelOdometrySample", "speed_m_s", sample.speed_m_s);
  RequireFinite("WheelOdometrySample", "yaw_rate_rad_s", sample.yaw_rate_rad_s);
  if (has_last_) {
    const double dt = sample.t - last_.t;
    if (!(dt > 0)) {
      throw std::invalid_argument("DeadReckoner::Update: sample.t (" + detail::FormatValue(sample.t) +
                                  " s) must be after the previous sample's (" +
                                  detail::FormatValue(last_.t) + " s)");
    }
    pose_ = IntegrateArc(pose_, 0.5 * (last_.speed_m_s + sample.speed_m_s),
                         0.5 * (last_.yaw_rate_rad_s + sample.yaw_rate_rad_s), dt);
  }
  last_ = sample;
  has_last_ = true;
}

}  // namespace svr::vehicle
