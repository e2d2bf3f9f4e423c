#include "svr/virtual_world/passthrough_feed.h"

namespace svr::virtual_world {

bool PassthroughFeed::Calibrate(const PassthroughConfig& config) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (passthrough_) return false;
  passthrough_.emplace(config);
  return true;
}

bool PassthroughFeed::calibrated() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return passthrough_.has_value();
}

FeedOutcome PassthroughFeed::Push(const PhysicalPoseSample& sample) {
  std::lock_guard<std::mutex> lock(mutex_);
  FeedOutcome outcome;
  if (!passthrough_) {
    outcome.result = FeedResult::kNotCalibrated;
    return outcome;
  }
  if (!WithinPoseBounds(sample.X_physical_base.translation(), sample.v_physical_base, sample.w_physical_base) ||
      !sample.X_physical_base.linear().allFinite()) {
    outcome.result = FeedResult::kImplausible;
    return outcome;
  }
  if (last_fed_ns_ && sample.t_ns <= *last_fed_ns_) {
    outcome.result = FeedResult::kRepeatedOrOld;
    return outcome;
  }
  last_fed_ns_ = sample.t_ns;
  outcome.result = FeedResult::kFed;
  outcome.released = passthrough_->Push(sample);
  return outcome;
}

}  // namespace svr::virtual_world
