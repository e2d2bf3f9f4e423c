#pragma once

// Recovery data for imitation learning (Codevilla et al. 2018, "End-to-end driving via
// conditional imitation learning", section V-B): while a dataset is recorded, temporally
// correlated perturbations are added to the steering the vehicle receives, so it drifts off the
// lane centre the way a learned policy would, and the *driver's* correcting command is what gets
// recorded as the label. Without such samples a network never sees how to come back.
//
// A perturbation is a triangular pulse: starting at a random time (a Poisson process of rate
// events_per_s), it ramps linearly to a signed peak and back over its duration, added to the
// driver's steer; the label is the driver's own decision, which already fights the pulse (the
// expert corrects within a control period), so the peaks are large. Pulses do not
// overlap; the next one is drawn after the current one ends. Deterministic for a seed and the
// sequence of decision times.

#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "svr/policy/policy.h"

namespace svr::eval {

struct SteeringNoiseConfig {
  double events_per_s = 0.2;     ///< mean pulses per second of drive, in [0, 10]; 0 = none
  double min_duration_s = 0.5;   ///< pulse duration, uniform in [min, max], s, > 0
  double max_duration_s = 2.0;
  double max_amplitude = 0.7;    ///< peak |steer| added, uniform in [0.5, 1] x this, in [0, 1]
  std::uint64_t seed = 1;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

class NoisySteeringPolicy : public policy::Policy {
 public:
  /// @throws std::invalid_argument if @p driver is null or config.Validate() throws.
  NoisySteeringPolicy(std::unique_ptr<policy::Policy> driver, const SteeringNoiseConfig& config);

  /// The driver's decision with the current perturbation added to its steer (clamped to
  /// [-1, 1]); what the vehicle receives.
  policy::DriveDecision Decide(const policy::PolicyInput& input) override;
  std::string name() const override { return driver_->name(); }
  bool privileged() const override { return driver_->privileged(); }

  /// The driver's own decision at the last call: the label to record.
  const policy::DriveDecision& label() const { return label_; }
  /// The steer added at the last call (0 between pulses).
  double perturbation() const { return perturbation_; }

 private:
  void DrawNextPulse(double after_s);
  double PulseAt(double t_s) const;

  std::unique_ptr<policy::Policy> driver_;
  SteeringNoiseConfig config_;
  std::mt19937_64 random_;
  bool scheduled_ = false;
  double pulse_start_s_ = 0;
  double pulse_duration_s_ = 0;
  double pulse_peak_ = 0;
  policy::DriveDecision label_;
  double perturbation_ = 0;
};

}  // namespace svr::eval
