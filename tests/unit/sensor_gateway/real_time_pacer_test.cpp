#include "svr/gateway/real_time_pacer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace svr::gateway {
namespace {

constexpr Nanoseconds kMs = 1'000'000;

/// A wall clock that only moves when told to, or when slept on.
class FakeClock : public PacerClock {
 public:
  Nanoseconds Now() override { return now; }
  void SleepUntil(Nanoseconds wall_ns) override {
    ++sleeps;
    if (wall_ns > now) now = wall_ns;
  }
  Nanoseconds now = 123 * kMs;
  int sleeps = 0;
};

/// Runs `steps` steps of 10 ms simulated time, each costing `compute` of wall time, at
/// `rtf`; returns the final statistics. The loop: compute a step, then wait until it is due.
PacerStats RunSteps(double rtf, Nanoseconds compute, int steps, FakeClock& clock) {
  RealTimePacerConfig config;
  config.real_time_factor = rtf;
  RealTimePacer pacer(config, clock);
  const Nanoseconds sim0 = 1'000'000 * kMs;
  pacer.Start(sim0);
  for (int i = 1; i <= steps; ++i) {
    clock.now += compute;
    pacer.WaitUntil(sim0 + i * 10 * kMs);
  }
  return pacer.stats();
}

TEST(RealTimePacer, RealTimeSleepsTheRestOfEachStep) {
  FakeClock clock;
  const Nanoseconds wall0 = clock.now;
  const PacerStats stats = RunSteps(1.0, 2 * kMs, 100, clock);
  EXPECT_EQ(clock.now - wall0, 1000 * kMs);  // 100 steps of 10 ms in exactly 1 s
  EXPECT_DOUBLE_EQ(stats.achieved_factor, 1.0);
  EXPECT_EQ(stats.sleeps, 100u);
  EXPECT_EQ(stats.lag_ns, -8 * kMs);  // 8 ms early at the last wait
  EXPECT_EQ(stats.overruns, 0u);
}

TEST(RealTimePacer, TwiceRealTimeTakesHalfTheWallTime) {
  FakeClock clock;
  const Nanoseconds wall0 = clock.now;
  const PacerStats stats = RunSteps(2.0, 2 * kMs, 100, clock);
  EXPECT_EQ(clock.now - wall0, 500 * kMs);
  EXPECT_DOUBLE_EQ(stats.achieved_factor, 2.0);
}

TEST(RealTimePacer, HalfSpeedTakesTwiceTheWallTime) {
  FakeClock clock;
  const Nanoseconds wall0 = clock.now;
  const PacerStats stats = RunSteps(0.5, 2 * kMs, 100, clock);
  EXPECT_EQ(clock.now - wall0, 2000 * kMs);
  EXPECT_DOUBLE_EQ(stats.achieved_factor, 0.5);
}

TEST(RealTimePacer, ZeroFactorNeverWaits) {
  FakeClock clock;
  const Nanoseconds wall0 = clock.now;
  const PacerStats stats = RunSteps(0.0, 2 * kMs, 100, clock);
  EXPECT_EQ(clock.sleeps, 0);
  EXPECT_EQ(clock.now - wall0, 200 * kMs);    // only the compute time
  EXPECT_DOUBLE_EQ(stats.achieved_factor, 5.0);  // 10 ms simulated per 2 ms of wall
  EXPECT_EQ(stats.overruns, 0u);
}

TEST(RealTimePacer, SmallLagIsCaughtUpWithoutAnOverrun) {
  FakeClock clock;
  RealTimePacer pacer({}, clock);
  pacer.Start(0);
  clock.now += 30 * kMs;  // a 30 ms hiccup on a 10 ms step: 20 ms behind, under max_lag 50 ms
  EXPECT_EQ(pacer.WaitUntil(10 * kMs).lag_ns, 20 * kMs);
  clock.now += 1 * kMs;
  EXPECT_EQ(pacer.WaitUntil(20 * kMs).lag_ns, 11 * kMs);  // still on the original schedule
  clock.now += 1 * kMs;
  EXPECT_EQ(pacer.WaitUntil(30 * kMs).lag_ns, 2 * kMs);
  EXPECT_EQ(pacer.stats().sleeps, 0u);
  clock.now += 1 * kMs;
  EXPECT_EQ(pacer.WaitUntil(40 * kMs).lag_ns, -7 * kMs);  // caught up: sleeps again
  EXPECT_EQ(pacer.stats().sleeps, 1u);
  EXPECT_EQ(pacer.stats().overruns, 0u);
  EXPECT_EQ(pacer.stats().max_lag_ns, 20 * kMs);
}

TEST(RealTimePacer, SustainedOverrunIsCountedAndReanchored) {
  FakeClock clock;
  // 30 ms of compute per 10 ms step at RTF 1: 20 ms more behind every step.
  const PacerStats stats = RunSteps(1.0, 30 * kMs, 10, clock);
  // Lags 20, 40, 60 (> 50: overrun, re-anchor), 20, 40, 60 (overrun), 20, 40, 60 (overrun), 20.
  EXPECT_EQ(stats.overruns, 3u);
  EXPECT_EQ(stats.dropped_ns, 3 * 60 * kMs);
  EXPECT_EQ(stats.lag_ns, 20 * kMs);
  EXPECT_EQ(stats.max_lag_ns, 60 * kMs);
  EXPECT_NEAR(stats.achieved_factor, 1.0 / 3.0, 1e-12);  // the truth, whatever the anchoring
  EXPECT_EQ(clock.sleeps, 0);
}

TEST(RealTimePacer, RejectsBadConfigAndBackwardsTime) {
  FakeClock clock;
  RealTimePacerConfig config;
  config.real_time_factor = -1;
  EXPECT_THAT([&] { RealTimePacer(config, clock); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("real_time_factor must be in [0, 100]")));
  RealTimePacer pacer({}, clock);
  pacer.WaitUntil(50 * kMs);
  EXPECT_THROW(pacer.WaitUntil(40 * kMs), std::invalid_argument);
}

}  // namespace
}  // namespace svr::gateway
