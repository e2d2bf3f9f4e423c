#pragma once

// The passthrough colocation (passthrough_colocation.h) as the virtual world service feeds
// it from the sim's ground-truth stream. Its calibration comes from the config at start or
// from the sim's true offset, whichever is given first; until then samples are dropped. While
// the sim holds its start it repeats the initial sample: a sample not after the last one fed
// is dropped, so the first is kept.
//
// Thread-safe: the calibration arrives on one DDS callback while samples arrive on another.

#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/virtual_world/pose_sample.h"

namespace svr::virtual_world {

/// What became of a ground-truth sample.
enum class FeedResult {
  kFed,             ///< went through the passthrough (which may hold it back for its rate or latency)
  kNotCalibrated,   ///< dropped: no calibration yet
  kRepeatedOrOld,   ///< dropped: its stamp is not after the last sample fed
  kImplausible,     ///< dropped: a non-finite or out-of-bounds pose or twist (WithinPoseBounds)
};

struct FeedOutcome {
  FeedResult result = FeedResult::kNotCalibrated;
  std::vector<PoseSample> released;  ///< virtual-frame poses released, in stamp order (kFed only)
};

class PassthroughFeed {
 public:
  /// Not calibrated: samples are dropped until Calibrate().
  PassthroughFeed() = default;

  /// Starts the passthrough with @p config unless one runs already (the first calibration wins).
  /// @return true if it started, false if it was already calibrated (@p config is ignored).
  /// @throws std::invalid_argument from config.Validate().
  bool Calibrate(const PassthroughConfig& config);

  bool calibrated() const;

  /// Feeds one ground-truth sample (see the file comment for when it is dropped).
  FeedOutcome Push(const PhysicalPoseSample& sample);

 private:
  mutable std::mutex mutex_;  // guards everything below
  std::optional<PassthroughColocation> passthrough_;
  std::optional<std::int64_t> last_fed_ns_;
};

}  // namespace svr::virtual_world
