#include "svr/synthesis/drive_action_latch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::synthesis {
namespace {

constexpr double kSecondsPerNs = 1e-9;
constexpr double kFullSteer = 1.0;  // DriveStatus.steer's range is [-1, 1]

}  // namespace

DriveActionLatch::DriveActionLatch(double max_steer_rad, double max_age_s)
    : max_steer_rad_(max_steer_rad), max_age_s_(max_age_s) {
  if (!std::isfinite(max_steer_rad) || max_steer_rad <= 0) {
    throw std::invalid_argument("DriveActionLatch: max_steer_rad must be finite and > 0, got " +
                                std::to_string(max_steer_rad));
  }
  if (!std::isfinite(max_age_s) || max_age_s <= 0) {
    throw std::invalid_argument("DriveActionLatch: max_age_s must be finite and > 0, got " +
                                std::to_string(max_age_s));
  }
}

void DriveActionLatch::SetAppliedSteer(std::int64_t stamp_ns, double applied_steer) {
  if (!std::isfinite(applied_steer)) return;
  steer_rad_ = std::clamp(applied_steer, -kFullSteer, kFullSteer) * max_steer_rad_;
  steer_stamp_ns_ = stamp_ns;
}

void DriveActionLatch::SetSpeed(std::int64_t stamp_ns, double speed_mps) {
  if (!std::isfinite(speed_mps)) return;
  speed_mps_ = speed_mps;
  speed_stamp_ns_ = stamp_ns;
}

bool DriveActionLatch::IsRecent(std::int64_t part_stamp_ns, std::int64_t stamp_ns) const {
  if (part_stamp_ns == kNever) return false;
  return std::abs(static_cast<double>(stamp_ns - part_stamp_ns) * kSecondsPerNs) <= max_age_s_;
}

DriveAction DriveActionLatch::At(std::int64_t stamp_ns) const {
  DriveAction action;
  if (IsRecent(speed_stamp_ns_, stamp_ns)) action.speed_mps = speed_mps_;
  if (IsRecent(steer_stamp_ns_, stamp_ns)) action.steer_rad = steer_rad_;
  return action;
}

}  // namespace svr::synthesis
