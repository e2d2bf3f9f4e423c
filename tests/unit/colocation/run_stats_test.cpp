// ColocationRunRecorder: scans counted as processed or skipped, no status while initialising,
// the VR matching mean over the matched virtual scans only, the snapshot's status.

#include <gtest/gtest.h>

#include "svr/colocation/run_stats.h"

namespace svr::colocation {
namespace {

ScanReport Skipped(const std::string& why) {
  ScanReport report;
  report.skipped = why;
  return report;
}

VrMatchingError Matching(std::size_t associated, double mean_m) {
  VrMatchingError error;
  error.associated = associated;
  error.mean_m = mean_m;
  return error;
}

TEST(ColocationRunRecorder, CountsScansAndPublishesNoStatusWhileInitialising) {
  ColocationRunRecorder recorder;
  EXPECT_FALSE(recorder.CountScanReport(Skipped(kSkippedInitialising)));
  EXPECT_TRUE(recorder.CountScanReport(Skipped("rate limit")));
  EXPECT_TRUE(recorder.CountScanReport(ScanReport{}));
  recorder.CountImu();
  recorder.CountImu();
  const ColocationRunStats stats = recorder.Snapshot(FilterStatus::kTracking);
  EXPECT_EQ(stats.scans_processed, 1U);
  EXPECT_EQ(stats.scans_skipped, 2U);
  EXPECT_EQ(stats.imu, 2U);
  EXPECT_EQ(stats.status, "tracking");
}

TEST(ColocationRunRecorder, AveragesVrMatchingOverTheScansWithAssociatedPoints) {
  ColocationRunRecorder recorder;
  EXPECT_FALSE(recorder.last_vr_matching().has_value());
  recorder.CountVrMatching(Matching(100, 0.02));
  recorder.CountVrMatching(Matching(0, 0.0));  // nothing associated: kept as the latest, not averaged
  EXPECT_EQ(recorder.last_vr_matching()->associated, 0U);
  recorder.CountVrMatching(Matching(50, 0.04));
  const ColocationRunStats stats = recorder.Snapshot(FilterStatus::kLioOnly);
  EXPECT_EQ(stats.virtual_scans_matched, 2U);
  EXPECT_DOUBLE_EQ(stats.mean_vr_matching_error_m, 0.03);  // (0.02 + 0.04) / 2
  EXPECT_DOUBLE_EQ(recorder.last_vr_matching()->mean_m, 0.04);
}

}  // namespace
}  // namespace svr::colocation
