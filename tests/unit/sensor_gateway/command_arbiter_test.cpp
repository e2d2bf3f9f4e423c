#include "svr/gateway/command_arbiter.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace svr::gateway {
namespace {

using ::testing::HasSubstr;

constexpr Nanoseconds kMs = 1'000'000;
constexpr Nanoseconds kT0 = 1'000 * kMs;  // an arbitrary start, away from 0

DriveRequest Request(DriveSource source, Nanoseconds stamp, double steer = 0.1, double throttle = 0.5,
                     double brake = 0) {
  DriveRequest r;
  r.source = source;
  r.steer = steer;
  r.throttle = throttle;
  r.brake = brake;
  r.stamp_ns = stamp;
  return r;
}

CommandArbiterConfig Config(DriveMode mode) {
  CommandArbiterConfig c;
  c.initial_mode = mode;
  return c;
}

void ExpectBraking(const ArbiterOutput& out, double held_steer) {
  EXPECT_EQ(out.source, DriveSource::kSafety);
  EXPECT_EQ(out.applied.throttle, 0.0);
  EXPECT_EQ(out.applied.brake, 1.0);
  EXPECT_EQ(out.applied.steer, held_steer);
}

TEST(CommandArbiter, StartsBrakingWithNoCommand) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  const ArbiterOutput out = arbiter.Output(kT0);
  EXPECT_EQ(out.state, ArbiterState::kNoCommand);
  ExpectBraking(out, 0.0);
  EXPECT_THAT(out.reason, HasSubstr("no command from expert"));
}

TEST(CommandArbiter, ModeSourceDrives) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  ASSERT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0, 0.2, 0.4), kT0), SubmitResult::kAccepted);
  const ArbiterOutput out = arbiter.Output(kT0 + 10 * kMs);
  EXPECT_EQ(out.state, ArbiterState::kDriving);
  EXPECT_EQ(out.source, DriveSource::kExpert);
  EXPECT_EQ(out.applied.steer, 0.2);
  EXPECT_EQ(out.applied.throttle, 0.4);
  EXPECT_EQ(out.applied.brake, 0.0);
}

TEST(CommandArbiter, HumanOverridesExpertWhileFreshThenExpertResumes) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  arbiter.Submit(Request(DriveSource::kExpert, kT0, 0.2), kT0);
  arbiter.Submit(Request(DriveSource::kHuman, kT0 + 1 * kMs, -0.7, 0.0, 0.3), kT0 + 1 * kMs);
  arbiter.Submit(Request(DriveSource::kExpert, kT0 + 2 * kMs, 0.2), kT0 + 2 * kMs);
  ArbiterOutput out = arbiter.Output(kT0 + 5 * kMs);
  EXPECT_EQ(out.source, DriveSource::kHuman);
  EXPECT_EQ(out.applied.steer, -0.7);
  EXPECT_EQ(out.applied.brake, 0.3);
  // Human stale at 1 ms + 200 ms; the expert keeps sending, so it takes over.
  arbiter.Submit(Request(DriveSource::kExpert, kT0 + 150 * kMs, 0.25), kT0 + 150 * kMs);
  out = arbiter.Output(kT0 + 201 * kMs);
  EXPECT_EQ(out.source, DriveSource::kExpert);
  EXPECT_EQ(out.applied.steer, 0.25);
}

TEST(CommandArbiter, ModeGatesAutomaticSources) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kPolicy, kT0), kT0), SubmitResult::kSourceNotAllowed);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kUnknown, kT0), kT0), SubmitResult::kSourceNotAllowed);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kSafety, kT0), kT0), SubmitResult::kSourceNotAllowed);
  EXPECT_EQ(arbiter.Submit(Request(static_cast<DriveSource>(9), kT0), kT0), SubmitResult::kSourceNotAllowed);
  EXPECT_EQ(arbiter.counters().source_not_allowed, 4u);
  EXPECT_EQ(arbiter.Output(kT0).state, ArbiterState::kNoCommand);

  arbiter.SetMode(DriveMode::kManual);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + kMs), kT0 + kMs), SubmitResult::kSourceNotAllowed);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kHuman, kT0 + kMs), kT0 + kMs), SubmitResult::kAccepted);
  EXPECT_EQ(arbiter.Output(kT0 + 2 * kMs).source, DriveSource::kHuman);
}

TEST(CommandArbiter, ModeChangeForgetsTheOldSourcesCommand) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  arbiter.Submit(Request(DriveSource::kExpert, kT0, 0.3), kT0);
  EXPECT_EQ(arbiter.Output(kT0).state, ArbiterState::kDriving);
  arbiter.SetMode(DriveMode::kAutoPolicy);
  ArbiterOutput out = arbiter.Output(kT0 + kMs);
  EXPECT_EQ(out.state, ArbiterState::kNoCommand);
  ExpectBraking(out, 0.3);  // steer held from the last applied command
  // Back to expert: its pre-switch command (still within the timeout) must not drive again.
  arbiter.SetMode(DriveMode::kAutoExpert);
  EXPECT_EQ(arbiter.Output(kT0 + 2 * kMs).state, ArbiterState::kNoCommand);
  arbiter.Submit(Request(DriveSource::kPolicy, kT0 + 3 * kMs), kT0 + 3 * kMs);
  EXPECT_EQ(arbiter.counters().source_not_allowed, 1u);
}

TEST(CommandArbiter, WatchdogTripsAtExactlyTheTimeoutAndRecovers) {
  CommandArbiter arbiter(Config(DriveMode::kAutoPolicy));
  arbiter.Submit(Request(DriveSource::kPolicy, kT0, 0.4), kT0);
  // Fresh while now - stamp < 200 ms: the last driving instant is 199.999999 ms.
  EXPECT_EQ(arbiter.Output(kT0 + 200 * kMs - 1).state, ArbiterState::kDriving);
  const ArbiterOutput stopped = arbiter.Output(kT0 + 200 * kMs);
  EXPECT_EQ(stopped.state, ArbiterState::kWatchdogStop);
  ExpectBraking(stopped, 0.4);
  EXPECT_THAT(stopped.reason, HasSubstr("watchdog: no policy command for 0.200 s (timeout 0.200 s)"));
  EXPECT_EQ(arbiter.counters().watchdog_trips, 1u);
  EXPECT_EQ(arbiter.Output(kT0 + 300 * kMs).state, ArbiterState::kWatchdogStop);
  EXPECT_EQ(arbiter.counters().watchdog_trips, 1u);  // one trip, however long it lasts

  arbiter.Submit(Request(DriveSource::kPolicy, kT0 + 310 * kMs, -0.1), kT0 + 310 * kMs);
  const ArbiterOutput resumed = arbiter.Output(kT0 + 311 * kMs);
  EXPECT_EQ(resumed.state, ArbiterState::kDriving);
  EXPECT_EQ(resumed.applied.steer, -0.1);
}

TEST(CommandArbiter, TimeoutIsConfigurable) {
  CommandArbiterConfig config = Config(DriveMode::kAutoPolicy);
  config.command_timeout_s = 0.05;
  CommandArbiter arbiter(config);
  arbiter.Submit(Request(DriveSource::kPolicy, kT0), kT0);
  EXPECT_EQ(arbiter.Output(kT0 + 49 * kMs).state, ArbiterState::kDriving);
  EXPECT_EQ(arbiter.Output(kT0 + 50 * kMs).state, ArbiterState::kWatchdogStop);
}

TEST(CommandArbiter, EstopLatchesUntilClearedEvenWithFreshCommands) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  arbiter.Submit(Request(DriveSource::kExpert, kT0, 0.2), kT0);
  arbiter.Output(kT0);
  arbiter.SetEmergencyStop(true, "bumper");
  for (int i = 1; i <= 5; ++i) {
    const Nanoseconds t = kT0 + i * 20 * kMs;
    arbiter.Submit(Request(DriveSource::kExpert, t, 0.5), t);
    arbiter.Submit(Request(DriveSource::kHuman, t, 0.6), t);
    const ArbiterOutput out = arbiter.Output(t);
    EXPECT_EQ(out.state, ArbiterState::kEstop);
    ExpectBraking(out, 0.2);
    EXPECT_THAT(out.reason, HasSubstr("bumper"));
  }
  EXPECT_TRUE(arbiter.emergency_stop_engaged());
  EXPECT_EQ(arbiter.counters().estop_engagements, 1u);

  arbiter.SetEmergencyStop(false, "operator reset");
  EXPECT_FALSE(arbiter.emergency_stop_engaged());
  // Commands from before the clear are forgotten: no jump back to speed.
  EXPECT_EQ(arbiter.Output(kT0 + 101 * kMs).state, ArbiterState::kNoCommand);
  arbiter.Submit(Request(DriveSource::kExpert, kT0 + 120 * kMs, 0.1), kT0 + 120 * kMs);
  EXPECT_EQ(arbiter.Output(kT0 + 121 * kMs).state, ArbiterState::kDriving);
}

TEST(CommandArbiter, RejectsNonFiniteAndOutOfRangeAndCountsEach) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Nanoseconds t = kT0;
  const auto submit = [&](double steer, double throttle, double brake) {
    t += kMs;
    return arbiter.Submit(Request(DriveSource::kExpert, t, steer, throttle, brake), t);
  };
  EXPECT_EQ(submit(nan, 0.5, 0), SubmitResult::kNonFinite);
  EXPECT_EQ(submit(0, inf, 0), SubmitResult::kNonFinite);
  EXPECT_EQ(submit(0, 0, -inf), SubmitResult::kNonFinite);
  EXPECT_EQ(submit(1.0001, 0.5, 0), SubmitResult::kOutOfRange);
  EXPECT_EQ(submit(-1.5, 0.5, 0), SubmitResult::kOutOfRange);
  EXPECT_EQ(submit(0, 1.2, 0), SubmitResult::kOutOfRange);
  EXPECT_EQ(submit(0, -0.1, 0), SubmitResult::kOutOfRange);
  EXPECT_EQ(submit(0, 0, 1.01), SubmitResult::kOutOfRange);
  EXPECT_EQ(arbiter.counters().non_finite, 3u);
  EXPECT_EQ(arbiter.counters().out_of_range, 5u);
  EXPECT_EQ(arbiter.counters().accepted, 0u);
  EXPECT_EQ(arbiter.Output(t).state, ArbiterState::kNoCommand);  // nothing got through
  // The range ends themselves are valid.
  EXPECT_EQ(submit(-1, 1, 1), SubmitResult::kAccepted);
  EXPECT_EQ(arbiter.counters().rejected(), 8u);
}

TEST(CommandArbiter, RejectedCommandDoesNotReplaceTheValidOne) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  arbiter.Submit(Request(DriveSource::kExpert, kT0, 0.2), kT0);
  arbiter.Submit(Request(DriveSource::kExpert, kT0 + kMs, std::nan("")), kT0 + kMs);
  EXPECT_EQ(arbiter.Output(kT0 + 2 * kMs).applied.steer, 0.2);
}

TEST(CommandArbiter, BackwardsAndRepeatedStampsAreRejectedPerSource) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  ASSERT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + 10 * kMs, 0.1), kT0 + 10 * kMs), SubmitResult::kAccepted);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + 5 * kMs, 0.9), kT0 + 11 * kMs),
            SubmitResult::kStampNotIncreasing);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + 10 * kMs, 0.9), kT0 + 11 * kMs),
            SubmitResult::kStampNotIncreasing);
  // Another source's stamps are independent.
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kHuman, kT0 + 5 * kMs, 0.3), kT0 + 11 * kMs), SubmitResult::kAccepted);
  EXPECT_EQ(arbiter.counters().stamp_not_increasing, 2u);
  EXPECT_EQ(arbiter.counters().accepted_by_source[static_cast<int>(DriveSource::kExpert)], 1u);
  EXPECT_EQ(arbiter.counters().accepted_by_source[static_cast<int>(DriveSource::kHuman)], 1u);
}

TEST(CommandArbiter, FutureAndStaleStampsAreRejected) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  // max_future_stamp 50 ms: 50 ms ahead is accepted, 50 ms + 1 ns is not.
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + 50 * kMs + 1), kT0), SubmitResult::kFutureStamp);
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kExpert, kT0 + 50 * kMs), kT0), SubmitResult::kAccepted);
  // A future stamp does not extend freshness: stale 200 ms after arrival, not after the stamp.
  EXPECT_EQ(arbiter.Output(kT0 + 200 * kMs).state, ArbiterState::kWatchdogStop);
  // Already older than the timeout on arrival.
  EXPECT_EQ(arbiter.Submit(Request(DriveSource::kHuman, kT0 + 100 * kMs), kT0 + 300 * kMs), SubmitResult::kStale);
  EXPECT_EQ(arbiter.counters().future_stamp, 1u);
  EXPECT_EQ(arbiter.counters().stale, 1u);
}

TEST(CommandArbiter, ClockGoingBackwardsIsCountedAndIgnored) {
  CommandArbiter arbiter(Config(DriveMode::kAutoExpert));
  arbiter.Submit(Request(DriveSource::kExpert, kT0), kT0);
  EXPECT_EQ(arbiter.Output(kT0 + 250 * kMs).state, ArbiterState::kWatchdogStop);
  // An earlier `now` must not make the stale command fresh again.
  EXPECT_EQ(arbiter.Output(kT0 + 10 * kMs).state, ArbiterState::kWatchdogStop);
  EXPECT_EQ(arbiter.counters().clock_backwards, 1u);
}

TEST(CommandArbiterConfig, LoadsAndValidates) {
  const ConfigNode node = ConfigNode::FromString("command_timeout_s: 0.1\nmode: auto_policy\n", "arbiter.yaml");
  const CommandArbiterConfig config = CommandArbiterConfig::FromConfig(node);
  EXPECT_EQ(config.command_timeout_s, 0.1);
  EXPECT_EQ(config.initial_mode, DriveMode::kAutoPolicy);
  EXPECT_EQ(config.max_future_stamp_s, 0.05);

  const ConfigNode bad_mode = ConfigNode::FromString("mode: autopilot\n", "arbiter.yaml");
  EXPECT_THAT([&] { (void)CommandArbiterConfig::FromConfig(bad_mode); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("arbiter.yaml: key 'mode' (line 1): unknown drive mode 'autopilot'")));
  const ConfigNode bad_timeout = ConfigNode::FromString("command_timeout_s: 0\n", "arbiter.yaml");
  EXPECT_THAT([&] { (void)CommandArbiterConfig::FromConfig(bad_timeout); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("command_timeout_s")));
  CommandArbiterConfig direct;
  direct.command_timeout_s = std::nan("");
  EXPECT_THROW(direct.Validate(), ConfigError);
}

}  // namespace
}  // namespace svr::gateway
