#pragma once

// A driver as it behaves on a loaded machine: it sees the world late and decides less often.
// Over DDS the policy's inputs (obstacles, the ego's pose) are already old when it decides,
// and a busy core skips control periods; the harness steps on time, so this wrapper puts the
// lateness back in, deterministically, to test that a driver keeps its margins anyway.
//
//   observation delay d: each decision is made from the newest input at least d old (the
//                        first input while none is that old yet);
//   decide every k:      a new decision on every k-th call only, the last one held between.

#include <deque>
#include <memory>
#include <string>

#include "svr/policy/policy.h"

namespace svr::eval {

struct PolicyDelay {
  double observation_delay_s = 0;  ///< d, s, finite, in [0, 10]
  int decide_every = 1;            ///< k, control periods per decision, in [1, 100]

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

class DelayedPolicy : public policy::Policy {
 public:
  /// @throws std::invalid_argument if @p inner is null or delay.Validate() throws.
  DelayedPolicy(std::unique_ptr<policy::Policy> inner, const PolicyDelay& delay);

  policy::DriveDecision Decide(const policy::PolicyInput& input) override;
  std::string name() const override { return inner_->name(); }
  bool privileged() const override { return inner_->privileged(); }

 private:
  std::unique_ptr<policy::Policy> inner_;
  PolicyDelay delay_;
  std::deque<policy::PolicyInput> pending_;  // oldest first; front() is what the driver sees
  long calls_ = 0;
  policy::DriveDecision last_;
};

}  // namespace svr::eval
