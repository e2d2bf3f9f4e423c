#pragma once

// What the colocation service counts over a run, for its progress log and final summary:
// IMU readings, scans processed and skipped, and the VR matching error over the virtual scans
// it could be measured on. No DDS.

#include <cstdint>
#include <optional>
#include <string>

#include "svr/colocation/colocation.h"
#include "svr/colocation/vr_matching.h"

namespace svr::colocation {

struct ColocationRunStats {
  std::uint64_t imu = 0;
  std::uint64_t scans_processed = 0;
  std::uint64_t scans_skipped = 0;
  std::uint64_t virtual_scans_matched = 0;
  double mean_vr_matching_error_m = 0;  ///< over the matched virtual scans
  std::string status;
};

class ColocationRunRecorder {
 public:
  void CountImu() { ++stats_.imu; }

  /// Counts @p report as processed (nothing skipped) or skipped. Returns whether the service
  /// publishes a status for it: not for a scan skipped while initialising, as one status per
  /// scan while waiting says nothing new.
  bool CountScanReport(const ScanReport& report);

  /// Keeps @p error as the latest measurement; one with associated points also counts into
  /// the mean over the matched virtual scans.
  void CountVrMatching(const VrMatchingError& error);

  /// The latest VR matching measurement, nullopt before the first.
  const std::optional<VrMatchingError>& last_vr_matching() const { return last_vr_matching_; }

  /// The counts so far, with @p status as their status.
  ColocationRunStats Snapshot(FilterStatus status) const;

 private:
  ColocationRunStats stats_;
  std::optional<VrMatchingError> last_vr_matching_;
  double vr_matching_sum_m_ = 0;
};

}  // namespace svr::colocation
