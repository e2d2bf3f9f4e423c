// The closed-loop protocol of Table II (svr/eval/policy_evaluation.h): the expert keeps every
// run clean, a blind cruise hits the physical cut-in car, a driver that steers off the road
// is put back on its lane and counted each time, and the figures are what the runs say.

#include "svr/eval/policy_evaluation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "svr/policy/policy.h"

namespace svr::eval {
namespace {

using ::testing::HasSubstr;

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }

// A steady left curve wider than the avenue: off the road within a few seconds, every time.
class SteersOffTheRoad : public policy::Policy {
 public:
  policy::DriveDecision Decide(const policy::PolicyInput&) override {
    policy::DriveDecision d;
    d.actuators.steer = 0.3;
    d.actuators.throttle = 0.6;
    d.reason = "off the road";
    return d;
  }
  std::string name() const override { return "steers_off"; }
  bool privileged() const override { return false; }
};

EvaluationProtocol Short() {
  EvaluationProtocol protocol;
  protocol.routes = {Shipped("turns.yaml")};
  protocol.route_runs = 1;
  protocol.scenarios = {Shipped("cut_in.yaml")};
  protocol.scenario_runs = 1;
  protocol.max_run_s = 14;  // the cut-in's car has cut in and braked by then
  return protocol;
}

TEST(EvaluateDriver, TheExpertDrivesEveryRunCleanly) {
  const DriverEvaluation e = EvaluateDriver("expert", Short(), nullptr);
  ASSERT_EQ(e.runs.size(), 2u);
  EXPECT_EQ(e.InterventionsPerRoute(), 0.0);
  EXPECT_EQ(e.MissedTurnRate(), 0.0) << "junctions reached " << e.runs[0].junctions;
  EXPECT_GE(e.runs[0].junctions, 1) << "14 s of turns.yaml reach the right turn at x_west";
  EXPECT_EQ(e.SuccessRate("cut_in"), 1.0);
  EXPECT_EQ(e.AverageSuccessRate(), 1.0);
  EXPECT_GT(e.runs[1].progress_m, 3.0);
}

TEST(EvaluateDriver, ABlindCruiseHitsThePhysicalCutInCarAndFailsTheScenario) {
  EvaluationProtocol protocol = Short();
  protocol.routes.clear();
  protocol.max_run_s = 0;
  const DriverEvaluation blind = EvaluateDriver("cruise", protocol, [](const policy::PolicyContext& context) {
    return policy::MakePolicy("cruise", context);
  });
  ASSERT_EQ(blind.runs.size(), 1u);
  EXPECT_TRUE(blind.runs[0].agent_collision) << "the cruise is blind to the cutter";
  EXPECT_EQ(blind.SuccessRate("cut_in"), 0.0);
  EXPECT_EQ(blind.AverageSuccessRate(), 0.0);
}

TEST(EvaluateDriver, ADriverThatLeavesTheRoadIsPutBackAndCountedEachTime) {
  EvaluationProtocol protocol = Short();
  protocol.scenarios.clear();
  protocol.max_run_s = 12;
  const DriverEvaluation e = EvaluateDriver("steers_off", protocol, [](const policy::PolicyContext&) -> std::unique_ptr<policy::Policy> {
    return std::make_unique<SteersOffTheRoad>();
  });
  ASSERT_EQ(e.runs.size(), 1u);
  // Put back standing, it leaves the road again a second or two later: several interventions
  // in 12 s, each one counted, and the run goes on to its end.
  EXPECT_GE(e.runs[0].interventions, 3);
  EXPECT_NEAR(e.runs[0].drive_s, 12.0, 0.1);
  EXPECT_EQ(e.InterventionsPerRoute(), e.runs[0].interventions);
  EXPECT_TRUE(std::isnan(e.SuccessRate("cut_in"))) << "no scenario run";
}

// Never turns: at turns.yaml's first junction (a right turn) it goes straight on, is put
// through the junction onto the route's lane after it and drives on from there; the trace
// shows the put-back on the route and the progress made after it.
class NeverTurns : public policy::Policy {
 public:
  policy::DriveDecision Decide(const policy::PolicyInput& input) override {
    policy::DriveDecision d;
    d.actuators.throttle = input.ego_speed_mps < 0.4 ? 0.5 : 0.25;
    d.reason = "straight on";
    return d;
  }
  std::string name() const override { return "never_turns"; }
  bool privileged() const override { return false; }
};

TEST(EvaluateDriver, AMissedTurnIsPutThroughTheJunctionAndTheRunDrivesOnFromThere) {
  EvaluationProtocol protocol = Short();
  protocol.scenarios.clear();
  protocol.max_run_s = 16;
  protocol.trace_period_s = 0.25;
  const DriverEvaluation e = EvaluateDriver("never_turns", protocol, [](const policy::PolicyContext&) -> std::unique_ptr<policy::Policy> {
    return std::make_unique<NeverTurns>();
  });
  ASSERT_EQ(e.runs.size(), 1u);
  const EvaluationRun& run = e.runs[0];
  ASSERT_GE(run.missed_turns, 1);
  ASSERT_FALSE(run.trace.empty());
  int placed = 0;
  double progress_at_first_placement = -1;
  for (std::size_t i = 1; i < run.trace.size(); ++i) {
    EXPECT_GE(run.trace[i].t_s, run.trace[i - 1].t_s);
    if (!run.trace[i].placed) continue;
    ++placed;
    if (progress_at_first_placement < 0) progress_at_first_placement = run.trace[i].progress_m;
    EXPECT_GT(run.trace[i].speed_mps, 0.2) << "picked up while driving";
    ASSERT_LT(i + 1, run.trace.size());
    EXPECT_LT(run.trace[i + 1].speed_mps, 0.05) << "set down standing, one step later";
    EXPECT_NEAR(run.trace[i + 1].t_s, run.trace[i].t_s + 0.05, 1e-6);
  }
  EXPECT_EQ(placed, run.missed_turns + run.interventions);
  // Driven on after the put-back: progress grew by more than a metre.
  EXPECT_GT(run.progress_m, progress_at_first_placement + 1.0)
      << "progress " << run.progress_m << " m, at the put-back " << progress_at_first_placement << " m";
}

TEST(EvaluateDriver, RunsAreSeededByScenarioAndRunNotByDriver) {
  EvaluationProtocol protocol = Short();
  protocol.routes.clear();
  protocol.scenario_runs = 2;
  protocol.max_run_s = 3;
  const DriverEvaluation a = EvaluateDriver("a", protocol, nullptr);
  const DriverEvaluation b = EvaluateDriver("b", protocol, nullptr);
  ASSERT_EQ(a.runs.size(), 2u);
  EXPECT_EQ(a.runs[0].seed, b.runs[0].seed);
  EXPECT_NE(a.runs[0].seed, a.runs[1].seed);
  EXPECT_EQ(a.runs[1].progress_m, b.runs[1].progress_m) << "deterministic";
}

// Standing still touches nothing and is still no success.
class StandsStill : public policy::Policy {
 public:
  policy::DriveDecision Decide(const policy::PolicyInput&) override {
    policy::DriveDecision d;
    d.actuators.brake = 1.0;
    return d;
  }
  std::string name() const override { return "stands_still"; }
  bool privileged() const override { return false; }
};

TEST(EvaluateDriver, StandingStillIsNoSuccess) {
  EvaluationProtocol protocol = Short();
  protocol.routes.clear();
  protocol.max_run_s = 8;
  const DriverEvaluation e = EvaluateDriver("still", protocol, [](const policy::PolicyContext&) -> std::unique_ptr<policy::Policy> {
    return std::make_unique<StandsStill>();
  });
  ASSERT_EQ(e.runs.size(), 1u);
  EXPECT_FALSE(e.runs[0].agent_collision);
  EXPECT_FALSE(e.runs[0].success);
  EXPECT_EQ(e.SuccessRate("cut_in"), 0.0);
}

TEST(EvaluationProtocol, RefusesBadValues) {
  EvaluationProtocol protocol = Short();
  protocol.camera_rate_hz = 0;
  EXPECT_THAT([&] { protocol.Validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("EvaluationProtocol.camera_rate_hz must be in (0, 30] Hz")));
  protocol = Short();
  protocol.routes.clear();
  protocol.scenarios.clear();
  EXPECT_THROW(protocol.Validate(), std::invalid_argument);
  protocol = Short();
  protocol.max_run_s = std::nan("");
  EXPECT_THROW(protocol.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace svr::eval
