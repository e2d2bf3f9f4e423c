#pragma once

// The latest drive action (speed and steer angle) for MAAF, each part with its stamp. MAAF
// predicts the path from the action at the real frame's instant; an action older than
// max_age_s says nothing about now, so that part is taken as 0 (standing still, straight) and
// the path covers only MotionFilterConfig::min_lookahead_m.

#include <cstdint>
#include <limits>

#include "svr/synthesis/motion_filter.h"

namespace svr::synthesis {

class DriveActionLatch {
 public:
  /// @p max_steer_rad: the steer angle of a full applied steer (1); @p max_age_s: the oldest
  /// part still used. @throws std::invalid_argument unless both are > 0 and finite.
  DriveActionLatch(double max_steer_rad, double max_age_s);

  /// Keeps the applied steer @p applied_steer (clamped to [-1, 1]) times max_steer_rad, stamped
  /// @p stamp_ns. A non-finite @p applied_steer is ignored.
  void SetAppliedSteer(std::int64_t stamp_ns, double applied_steer);

  /// Keeps @p speed_mps (along base x) stamped @p stamp_ns. A non-finite speed is ignored.
  void SetSpeed(std::int64_t stamp_ns, double speed_mps);

  /// The action at @p stamp_ns: each part whose stamp is within max_age_s of it (either side),
  /// else 0 for that part (also before any was set).
  DriveAction At(std::int64_t stamp_ns) const;

 private:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
  bool IsRecent(std::int64_t part_stamp_ns, std::int64_t stamp_ns) const;

  double max_steer_rad_;
  double max_age_s_;
  double speed_mps_ = 0;
  std::int64_t speed_stamp_ns_ = kNever;
  double steer_rad_ = 0;
  std::int64_t steer_stamp_ns_ = kNever;
};

}  // namespace svr::synthesis
