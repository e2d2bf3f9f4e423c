// RunStatsRecorder: AR frames numbered from 1, fallbacks and the mean time, rejections logged
// the first time and then every 100th, the pairing counts in the snapshot.

#include <gtest/gtest.h>

#include "svr/synthesis/run_stats.h"

namespace svr::synthesis {
namespace {

SynthesisReport ReportOf(TransformSource source, double total_ms) {
  SynthesisReport report;
  report.transform_source = source;
  report.times.total_ms = total_ms;
  return report;
}

TEST(RunStatsRecorder, NumbersArFramesFromOneAndAveragesTheirTime) {
  RunStatsRecorder recorder;
  EXPECT_DOUBLE_EQ(recorder.Snapshot({}).mean_total_ms, 0.0);  // nothing yet: no division by 0
  EXPECT_EQ(recorder.AddComposited(ReportOf(TransformSource::kEstimated, 10.0)), 1U);
  EXPECT_EQ(recorder.AddComposited(ReportOf(TransformSource::kPreviousTransform, 20.0)), 2U);
  EXPECT_EQ(recorder.AddComposited(ReportOf(TransformSource::kIdentity, 30.0)), 3U);
  EXPECT_EQ(recorder.AddComposited(ReportOf(TransformSource::kNotRequested, 40.0)), 4U);
  const SynthesisRunStats stats = recorder.Snapshot({});
  EXPECT_EQ(stats.composited, 4U);
  EXPECT_EQ(stats.fallbacks, 2U);  // previous transform and identity; "not requested" is a choice
  EXPECT_DOUBLE_EQ(stats.mean_total_ms, 25.0);  // (10 + 20 + 30 + 40) / 4
}

TEST(RunStatsRecorder, LogsTheFirstFiveRejectionsThenEveryHundredth) {
  RunStatsRecorder recorder;
  int logged = 0;
  for (int i = 1; i <= 250; ++i) {
    const bool log = recorder.AddRejected();
    EXPECT_EQ(log, i <= 5 || i == 100 || i == 200) << "rejection " << i;
    logged += log ? 1 : 0;
  }
  EXPECT_EQ(logged, 7);
  EXPECT_EQ(recorder.rejected_input(), 250U);
}

TEST(RunStatsRecorder, SnapshotCarriesEveryCounterAndThePairing) {
  RunStatsRecorder recorder;
  recorder.AddRejected();
  recorder.AddSkippedBusy(3);
  recorder.AddFailed();
  recorder.AddSaved();
  PairingCounts pairing;
  pairing.paired = 5;
  pairing.unpaired_real = 2;
  const SynthesisRunStats stats = recorder.Snapshot(pairing);
  EXPECT_EQ(stats.rejected_input, 1U);
  EXPECT_EQ(stats.skipped_busy, 3U);
  EXPECT_EQ(stats.failed, 1U);
  EXPECT_EQ(stats.saved, 1U);
  EXPECT_EQ(stats.pairing.paired, 5U);
  EXPECT_EQ(stats.pairing.unpaired_real, 2U);
}

TEST(IsFallback, IsTrueOnlyForThePreviousTransformAndIdentity) {
  EXPECT_FALSE(IsFallback(TransformSource::kEstimated));
  EXPECT_TRUE(IsFallback(TransformSource::kPreviousTransform));
  EXPECT_TRUE(IsFallback(TransformSource::kIdentity));
  EXPECT_FALSE(IsFallback(TransformSource::kNotRequested));
}

TEST(ProgressLine, SaysEveryCounterAndTheMeanTimeToATenthOfAMillisecond) {
  SynthesisRunStats stats;
  stats.composited = 12;
  stats.fallbacks = 1;
  stats.pairing.paired = 13;
  stats.pairing.unpaired_virtual = 1;
  stats.skipped_busy = 1;
  stats.rejected_input = 2;
  stats.failed = 3;
  stats.mean_total_ms = 21.449;
  EXPECT_EQ(ProgressLine(stats),
            "synthesis: AR frames 12 (1 with a fallback transform) | paired 13 | unpaired real 0 virtual 1 | "
            "skipped busy 1 | rejected 2 | failed 3 | mean 21.4 ms");
}

}  // namespace
}  // namespace svr::synthesis
