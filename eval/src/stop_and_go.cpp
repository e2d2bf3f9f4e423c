#include "svr/eval/stop_and_go.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace svr::eval {
namespace {

constexpr double kMaxEventsPerS = 10;
/// Below this speed the vehicle stands (the expert's own standstill threshold is of this order).
constexpr double kStoodMps = 0.02;
/// Decision steps longer than this (a paused or restarted loop) do not count as moving time.
constexpr double kMaxStepS = 1.0;

void Require(bool ok, const char* field, double value, const char* rule) {
  if (ok) return;
  std::ostringstream message;
  message << "StopAndGoConfig." << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void StopAndGoConfig::Validate() const {
  Require(std::isfinite(events_per_s) && events_per_s >= 0 && events_per_s <= kMaxEventsPerS, "events_per_s",
          events_per_s, "in [0, 10]");
  Require(std::isfinite(min_stand_s) && min_stand_s > 0, "min_stand_s", min_stand_s, "finite and > 0");
  Require(std::isfinite(max_stand_s) && max_stand_s >= min_stand_s, "max_stand_s", max_stand_s,
          "finite and >= min_stand_s");
  Require(std::isfinite(brake) && brake > 0 && brake <= 1, "brake", brake, "in (0, 1]");
  Require(std::isfinite(min_speed_mps) && min_speed_mps >= 0, "min_speed_mps", min_speed_mps, "finite and >= 0");
}

StopAndGoPolicy::StopAndGoPolicy(std::unique_ptr<policy::Policy> driver, const StopAndGoConfig& config)
    : driver_(std::move(driver)), config_(config), random_(config.seed) {
  if (!driver_) throw std::invalid_argument("StopAndGoPolicy: no driver to interrupt");
  config_.Validate();
}

policy::DriveDecision StopAndGoPolicy::Decide(const policy::PolicyInput& input) {
  label_ = driver_->Decide(input);
  if (config_.events_per_s <= 0 || !std::isfinite(input.time_s) || !std::isfinite(input.ego_speed_mps)) {
    return label_;
  }
  const double dt = have_time_ ? input.time_s - last_time_s_ : 0.0;
  last_time_s_ = input.time_s;
  have_time_ = true;
  const double speed = std::abs(input.ego_speed_mps);
  if (phase_ == Phase::kDriving) {
    if (moving_s_until_event_ < 0) moving_s_until_event_ = std::exponential_distribution<double>(config_.events_per_s)(random_);
    if (speed > config_.min_speed_mps && dt > 0 && dt <= kMaxStepS) moving_s_until_event_ -= dt;
    if (moving_s_until_event_ <= 0 && speed > config_.min_speed_mps) {
      phase_ = Phase::kBraking;
      ++events_;
    }
  }
  if (phase_ == Phase::kBraking && speed < kStoodMps) {
    phase_ = Phase::kStanding;
    stand_until_s_ = input.time_s + std::uniform_real_distribution<double>(config_.min_stand_s, config_.max_stand_s)(random_);
  }
  if (phase_ == Phase::kStanding && input.time_s >= stand_until_s_) {
    phase_ = Phase::kDriving;
    moving_s_until_event_ = -1;
  }
  if (phase_ == Phase::kDriving) return label_;
  policy::DriveDecision applied = label_;
  applied.actuators.throttle = 0;
  applied.actuators.brake = config_.brake;
  return applied;
}

}  // namespace svr::eval
