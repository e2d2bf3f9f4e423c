#include "svr/eval/steering_noise.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace svr::eval {
namespace {

constexpr double kMaxEventsPerS = 10;
/// Peaks are drawn in [kMinPeakFraction, 1] x max_amplitude: a pulse too small to move the
/// vehicle off the lane centre teaches no recovery.
constexpr double kMinPeakFraction = 0.5;
/// Decision times this far past the current pulse's end draw the next pulse from the new time.
constexpr double kMaxCatchUpS = 60;

void Require(bool ok, const char* field, double value, const char* rule) {
  if (ok) return;
  std::ostringstream message;
  message << "SteeringNoiseConfig." << field << " must be " << rule << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void SteeringNoiseConfig::Validate() const {
  Require(std::isfinite(events_per_s) && events_per_s >= 0 && events_per_s <= kMaxEventsPerS, "events_per_s",
          events_per_s, "in [0, 10]");
  Require(std::isfinite(min_duration_s) && min_duration_s > 0, "min_duration_s", min_duration_s, "finite and > 0");
  Require(std::isfinite(max_duration_s) && max_duration_s >= min_duration_s, "max_duration_s", max_duration_s,
          "finite and >= min_duration_s");
  Require(std::isfinite(max_amplitude) && max_amplitude >= 0 && max_amplitude <= 1, "max_amplitude", max_amplitude,
          "in [0, 1]");
}

NoisySteeringPolicy::NoisySteeringPolicy(std::unique_ptr<policy::Policy> driver, const SteeringNoiseConfig& config)
    : driver_(std::move(driver)), config_(config), random_(config.seed) {
  if (!driver_) throw std::invalid_argument("NoisySteeringPolicy: no driver to perturb");
  config_.Validate();
}

void NoisySteeringPolicy::DrawNextPulse(double after_s) {
  std::exponential_distribution<double> wait(config_.events_per_s);
  std::uniform_real_distribution<double> duration(config_.min_duration_s, config_.max_duration_s);
  std::uniform_real_distribution<double> peak(kMinPeakFraction * config_.max_amplitude, config_.max_amplitude);
  std::bernoulli_distribution left(0.5);
  pulse_start_s_ = after_s + wait(random_);
  pulse_duration_s_ = duration(random_);
  pulse_peak_ = (left(random_) ? 1.0 : -1.0) * peak(random_);
  scheduled_ = true;
}

double NoisySteeringPolicy::PulseAt(double t_s) const {
  const double phase = (t_s - pulse_start_s_) / pulse_duration_s_;
  if (phase <= 0 || phase >= 1) return 0;
  return pulse_peak_ * (1 - std::abs(2 * phase - 1));  // 0 -> peak at the middle -> 0
}

policy::DriveDecision NoisySteeringPolicy::Decide(const policy::PolicyInput& input) {
  label_ = driver_->Decide(input);
  perturbation_ = 0;
  if (config_.events_per_s > 0 && std::isfinite(input.time_s)) {
    if (!scheduled_) DrawNextPulse(input.time_s);
    // A jump far ahead starts afresh instead of drawing every pulse in between.
    if (input.time_s - (pulse_start_s_ + pulse_duration_s_) > kMaxCatchUpS) DrawNextPulse(input.time_s);
    while (input.time_s >= pulse_start_s_ + pulse_duration_s_) DrawNextPulse(pulse_start_s_ + pulse_duration_s_);
    perturbation_ = PulseAt(input.time_s);
  }
  policy::DriveDecision applied = label_;
  applied.actuators.steer = std::clamp(label_.actuators.steer + perturbation_, -1.0, 1.0);
  return applied;
}

}  // namespace svr::eval
