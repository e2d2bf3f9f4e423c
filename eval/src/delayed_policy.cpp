#include "svr/eval/delayed_policy.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace svr::eval {
namespace {

constexpr double kMaxObservationDelayS = 10;
constexpr int kMaxDecideEvery = 100;
/// Input stamps are sums of control periods: this much rounding still counts as "old enough".
constexpr double kStampToleranceS = 1e-9;

}  // namespace

void PolicyDelay::Validate() const {
  if (!std::isfinite(observation_delay_s) || observation_delay_s < 0 || observation_delay_s > kMaxObservationDelayS) {
    std::ostringstream message;
    message << "PolicyDelay: observation_delay_s must be in [0, " << kMaxObservationDelayS << "] s, got "
            << observation_delay_s;
    throw std::invalid_argument(message.str());
  }
  if (decide_every < 1 || decide_every > kMaxDecideEvery) {
    throw std::invalid_argument("PolicyDelay: decide_every must be in [1, " + std::to_string(kMaxDecideEvery) +
                                "], got " + std::to_string(decide_every));
  }
}

DelayedPolicy::DelayedPolicy(std::unique_ptr<policy::Policy> inner, const PolicyDelay& delay)
    : inner_(std::move(inner)), delay_(delay) {
  if (!inner_) throw std::invalid_argument("DelayedPolicy: no policy to delay");
  delay_.Validate();
}

policy::DriveDecision DelayedPolicy::Decide(const policy::PolicyInput& input) {
  // Without a usable stamp no input can be older than another: this one is all there is.
  if (!std::isfinite(input.time_s)) pending_.clear();
  pending_.push_back(input);
  const double seen_until_s = input.time_s - delay_.observation_delay_s + kStampToleranceS;
  while (pending_.size() > 1 && pending_[1].time_s <= seen_until_s) pending_.pop_front();
  if (calls_++ % delay_.decide_every == 0) last_ = inner_->Decide(pending_.front());
  return last_;
}

}  // namespace svr::eval
