#pragma once

// Longitudinal recovery data for imitation learning, the counterpart of NoisySteeringPolicy
// (steering_noise.h): while a dataset is recorded, the vehicle is now and then made to brake to
// a stop and stand for a while although nothing asks for it, and the *driver's* own decision
// (which wants to go on) is what gets recorded as the label.
//
// Why: without it the only frames at standstill are the expert waiting behind a lead or at a red
// light, braked. A network trained on those learns "at 0 m/s: stay" (CIL's inertia problem,
// Codevilla et al. 2019) and, once stopped, never starts again: below the vehicle's rolling
// resistance (0.2 of full throttle on the LIMO model) a small throttle does not move it. The
// stops add frames of an open road at standstill and at low speed labelled with throttle.
//
// An event starts at a random time (a Poisson process of rate events_per_s, counted while the
// vehicle is moving faster than min_speed_mps); the vehicle then receives no throttle and
// `brake` until it stands (< 0.02 m/s), then stands braked for a time uniform in
// [min_stand_s, max_stand_s], then the driver has it again. Steer always passes through.
// Deterministic for a seed and the sequence of decision times and speeds.

#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "svr/policy/policy.h"

namespace svr::eval {

struct StopAndGoConfig {
  double events_per_s = 0.1;   ///< mean stops per second of drive, [0, 10]; 0 = none
  double min_stand_s = 0.5;    ///< standing time, uniform in [min, max], s, > 0
  double max_stand_s = 2.0;
  double brake = 0.5;          ///< brake applied while the event lasts, (0, 1]
  double min_speed_mps = 0.2;  ///< an event starts only while faster than this, >= 0
  std::uint64_t seed = 1;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

class StopAndGoPolicy : public policy::Policy {
 public:
  /// @throws std::invalid_argument if @p driver is null or config.Validate() throws.
  StopAndGoPolicy(std::unique_ptr<policy::Policy> driver, const StopAndGoConfig& config);

  /// The driver's decision, or during an event its steer with throttle 0 and the event's brake.
  policy::DriveDecision Decide(const policy::PolicyInput& input) override;
  std::string name() const override { return driver_->name(); }
  bool privileged() const override { return driver_->privileged(); }

  /// The driver's own decision at the last call: the label to record.
  const policy::DriveDecision& label() const { return label_; }
  /// Whether the last call was inside an event (braking or standing).
  bool stopping() const { return phase_ != Phase::kDriving; }
  /// Events started so far.
  std::uint64_t events() const { return events_; }

 private:
  enum class Phase { kDriving, kBraking, kStanding };

  std::unique_ptr<policy::Policy> driver_;
  StopAndGoConfig config_;
  std::mt19937_64 random_;
  Phase phase_ = Phase::kDriving;
  double moving_s_until_event_ = -1;  ///< < 0: not drawn yet
  double last_time_s_ = 0;
  bool have_time_ = false;
  double stand_until_s_ = 0;
  std::uint64_t events_ = 0;
  policy::DriveDecision label_;
};

}  // namespace svr::eval
