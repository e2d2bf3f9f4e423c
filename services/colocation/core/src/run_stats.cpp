#include "svr/colocation/run_stats.h"

namespace svr::colocation {

bool ColocationRunRecorder::CountScanReport(const ScanReport& report) {
  if (report.skipped.empty()) {
    ++stats_.scans_processed;
  } else {
    ++stats_.scans_skipped;
  }
  return report.skipped != kSkippedInitialising;
}

void ColocationRunRecorder::CountVrMatching(const VrMatchingError& error) {
  last_vr_matching_ = error;
  if (error.associated == 0) return;
  ++stats_.virtual_scans_matched;
  vr_matching_sum_m_ += error.mean_m;
  stats_.mean_vr_matching_error_m = vr_matching_sum_m_ / static_cast<double>(stats_.virtual_scans_matched);
}

ColocationRunStats ColocationRunRecorder::Snapshot(FilterStatus status) const {
  ColocationRunStats stats = stats_;
  stats.status = ToString(status);
  return stats;
}

}  // namespace svr::colocation
