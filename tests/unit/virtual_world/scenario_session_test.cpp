#include <cmath>
#include <optional>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/virtual_world/scenario_session.h"
#include "virtual_world_test_support.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;
using namespace svr::virtual_world::testing;

constexpr double kMinProgressM = 1.0;
constexpr double kProgressPeriodS = 2.0;
/// cut_in.yaml's duration_s, and a cap on the ticks a test drives (a little over it).
constexpr double kCutInDurationS = 20.0;
constexpr int kMaxTicks = 1100;

/// Ticks @p session at 50 Hz with the blind ego from scenario time 0 until the scenario has
/// finished; @return the ticks it took.
int DriveToTheEnd(ScenarioSession& session) {
  for (int k = 0; k < kMaxTicks; ++k) {
    const std::int64_t t_ns = kT0Ns + k * kTickNs;
    session.Tick(t_ns, PoseOf(BlindEgo(session.world(), k * 0.02), t_ns));
    if (session.final_outcome()) return k + 1;
  }
  return kMaxTicks;
}

TEST(PlanarStateOf, TakesPositionHeadingAndTheSpeedAlongTheHeading) {
  const double yaw = M_PI / 6;
  PoseSample pose = PoseSample::AtRest(0, Eigen::Isometry3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
  pose.p_virtual_base = Eigen::Vector3d(1.5, -2.0, 0.3);
  // 1 m/s along the heading plus 0.4 m/s sideways: only the first is speed.
  pose.v_virtual_base = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0) +
                        0.4 * Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0);
  const vehicle::VehicleState state = PlanarStateOf(pose);
  EXPECT_DOUBLE_EQ(state.x, 1.5);
  EXPECT_DOUBLE_EQ(state.y, -2.0);
  EXPECT_NEAR(state.yaw, yaw, 1e-12);
  EXPECT_NEAR(state.speed, 1.0, 1e-12);
}

TEST(ScenarioSession, WaitingTicksAreSteppedButNotRemembered) {
  ScenarioSession session(CutInConfig(), kMinProgressM, kProgressPeriodS);
  const std::optional<StepResult> waiting = session.Tick(kT0Ns, std::nullopt);
  ASSERT_TRUE(waiting.has_value());
  EXPECT_EQ(waiting->phase, ScenarioPhase::kWaitingForEgo);
  EXPECT_FALSE(session.last_tick_ns().has_value());
  // The first pose may start the scenario at the pose-less tick's very time.
  const std::optional<StepResult> start = session.Tick(kT0Ns, PoseOf(BlindEgo(session.world(), 0), kT0Ns));
  ASSERT_TRUE(start.has_value());
  EXPECT_EQ(start->phase, ScenarioPhase::kRunning);
  EXPECT_EQ(session.last_tick_ns(), kT0Ns);
}

TEST(ScenarioSession, StepsAtMostOncePerInstant) {
  ScenarioSession session(CutInConfig(), kMinProgressM, kProgressPeriodS);
  const PoseSample ego = PoseOf(BlindEgo(session.world(), 0), kT0Ns);
  ASSERT_TRUE(session.Tick(kT0Ns, ego).has_value());
  // The pose callback and the timer at the same instant, then a late timer tick: skipped,
  // where VirtualWorld::Step would throw on a time that is not after the last.
  EXPECT_FALSE(session.Tick(kT0Ns, ego).has_value());
  EXPECT_FALSE(session.Tick(kT0Ns - kTickNs, ego).has_value());
  EXPECT_EQ(session.last_tick_ns(), kT0Ns);
  const std::optional<StepResult> next = session.Tick(kT0Ns + kTickNs, std::nullopt);
  ASSERT_TRUE(next.has_value());
  EXPECT_TRUE(next->held_ego_pose);
  EXPECT_EQ(session.last_tick_ns(), kT0Ns + kTickNs);
}

TEST(ScenarioSession, FixesTheOutcomeOnTheFinishingTickAndStepsNoMore) {
  ScenarioSession session(CutInConfig(), kMinProgressM, kProgressPeriodS);
  const int ticks = DriveToTheEnd(session);
  ASSERT_TRUE(session.final_outcome().has_value()) << "not finished after " << ticks << " ticks";
  EXPECT_EQ(session.world().status().phase, ScenarioPhase::kFinished);
  EXPECT_NEAR(session.world().status().time_s, kCutInDurationS, 0.02 + 1e-9);
  // The blind ego runs into the braking cutter.
  const scenario::EpisodeOutcome& outcome = *session.final_outcome();
  EXPECT_FALSE(outcome.passed);
  EXPECT_GE(outcome.collisions, 1);
  EXPECT_THAT(outcome.reason, HasSubstr("cutter"));
  // The monitor has followed the ego: 0.5 m/s for about 20 s is about 10 m.
  EXPECT_NEAR(outcome.distance_m, kEgoSpeedMps * kCutInDurationS, 0.1);
  const std::int64_t last = *session.last_tick_ns();
  const std::int64_t later = last + kTickNs;
  EXPECT_FALSE(session.Tick(later, PoseOf(BlindEgo(session.world(), kCutInDurationS), later)).has_value());
  EXPECT_EQ(session.last_tick_ns(), last);
  EXPECT_EQ(session.CurrentOutcome().collisions, outcome.collisions);
}

TEST(ScenarioSession, AProgressLineIsDueOncePerPeriodOfRunningTime) {
  ScenarioSession session(CutInConfig(), kMinProgressM, kProgressPeriodS);
  session.Tick(kT0Ns, std::nullopt);
  EXPECT_FALSE(session.TakeProgressLine()) << "not while waiting for the ego";
  int due = 0;
  int first_due_tick = -1;
  for (int k = 0; k <= 250; ++k) {  // scenario time 0 .. 5 s
    const std::int64_t t_ns = kT0Ns + (k + 1) * kTickNs;
    session.Tick(t_ns, PoseOf(BlindEgo(session.world(), k * 0.02), t_ns));
    if (session.TakeProgressLine()) {
      ++due;
      if (first_due_tick < 0) first_due_tick = k;
    }
    EXPECT_FALSE(session.TakeProgressLine()) << "taken twice at tick " << k;
  }
  // Due at 0, 2 and 4 s.
  EXPECT_EQ(first_due_tick, 0);
  EXPECT_EQ(due, 3);
}

TEST(ScenarioSession, RejectsOutOfRangeParametersNamingThem) {
  try {
    ScenarioSession session(CutInConfig(), -0.5, kProgressPeriodS);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("min_progress_m must be >= 0 and finite, got -0.5"));
  }
  try {
    ScenarioSession session(CutInConfig(), kMinProgressM, 0.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("progress_period_s must be > 0 and finite, got 0"));
  }
}

}  // namespace
}  // namespace svr::virtual_world
