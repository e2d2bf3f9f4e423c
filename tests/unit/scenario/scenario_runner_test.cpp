#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scenario_test_world.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/world/road_geometry.h"

namespace svr::scenario {
namespace {

using ::testing::ElementsAre;

constexpr double kDt = 0.01;                 // s, runner step
constexpr world::InstanceId kFirstAgent = 100;
// Positions integrate speed with steps of kDt; a speed ramp adds at most accel*dt^2 per step.
constexpr double kPositionToleranceM = 1e-6;

const world::World& World() {
  static const world::World kWorld = testing::TestWorld();
  return kWorld;
}

double LaneY(int lane) { return world::LaneOffset(*World().FindRoad("avenue"), lane); }

/// The ego moving east along lane 0 at constant speed from x0.
vehicle::VehicleState EgoAt(double t, double x0 = 1.0, double speed = 0.5) {
  vehicle::VehicleState ego;
  ego.x = x0 + speed * t;
  ego.y = LaneY(0);
  ego.speed = speed;
  ego.t = t;
  return ego;
}

Scenario FromYaml(const std::string& agents, const std::string& ego_start = "{road: avenue, lane: 0, s_m: 1.0}") {
  return LoadScenarioFromString("name: t\nworld: w.yaml\nduration_s: 30\nego:\n  start: " + ego_start +
                                    "\nagents:\n" + agents,
                                "t.yaml", World());
}

TEST(ScenarioRunner, LaneAgentDrivesAlongItsLaneAtItsSpeed) {
  ScenarioRunner runner(FromYaml("  - {id: car, start: {road: avenue, lane: 1, s_m: 2.0}, speed_mps: 0.4}\n"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  for (int i = 1; i <= 300; ++i) runner.Step(kDt, EgoAt(i * kDt, -5.0));
  const AgentState& car = runner.agents().at(0);
  // 3 s at 0.4 m/s from s = 2 m on an eastbound lane along +x: x = 2 + 1.2 = 3.2 m.
  EXPECT_NEAR(car.pose.x, 3.2, kPositionToleranceM);
  EXPECT_NEAR(car.pose.y, LaneY(1), kPositionToleranceM);
  EXPECT_NEAR(car.pose.yaw, 0.0, 1e-9);
  EXPECT_EQ(car.instance, kFirstAgent);
  EXPECT_TRUE(runner.collisions().empty());
}

TEST(ScenarioRunner, WestboundLanesRunAgainstTheCentreline) {
  ScenarioRunner runner(FromYaml("  - {id: car, start: {road: avenue, lane: 3, s_m: 0.0}, speed_mps: 0.5}\n"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  runner.Step(kDt, EgoAt(0, -5.0));
  // Lane 3 starts at the east end (x = 20) heading west.
  EXPECT_NEAR(runner.agents()[0].pose.x, 20 - 0.5 * kDt, 1e-6);
  EXPECT_NEAR(runner.agents()[0].pose.y, LaneY(3), 1e-6);
}

TEST(ScenarioRunner, AgentThatObeysLightsWaitsAtRedAndGoesOnGreen) {
  // Light red for t < 4 s at the stop line x = 5 m. The agent's front starts at 3 + 0.16 m at
  // 0.5 m/s and would cross the line after (5 - 3.16) / 0.5 = 3.7 s: it must brake and wait.
  ScenarioRunner runner(
      FromYaml("  - {id: car, start: {road: avenue, lane: 0, s_m: 3.0}, speed_mps: 0.5, obeys_lights: true}\n",
               "{road: avenue, lane: 1, s_m: 0.0}"),
      World(), vehicle::VehicleParams{}, kFirstAgent);
  double max_front_while_red = 0;
  for (int i = 1; i <= 1000; ++i) {
    runner.Step(kDt, EgoAt(i * kDt, -10.0, 0.0));
    const AgentState& car = runner.agents()[0];
    if (runner.time_s() < 4.0) max_front_while_red = std::max(max_front_while_red, car.pose.x + car.size.x() / 2);
  }
  EXPECT_LT(max_front_while_red, 5.0) << "crossed the stop line on red";
  EXPECT_GT(max_front_while_red, 4.8) << "stopped far short of the line";
  EXPECT_GT(runner.agents()[0].pose.x, 6.0) << "did not go on green";
}

TEST(ScenarioRunner, CutInPassesChangesLaneThenBrakesInOrder) {
  ScenarioRunner runner(FromYaml(R"(  - id: cutter
    start: {road: avenue, lane: 1, s_m: 0.5}
    speed_mps: 0.5
    events:
      - {id: pass, when: {time_s: 0.5}, do: {set_speed_mps: 0.9, accel_mps2: 1.0}}
      - {id: cut, when: {ahead_of_ego_m: 0.6}, do: {change_lane: 0, duration_s: 1.0}}
      - {id: brake, when: {after_event: {id: cut, delay_s: 1.2}}, do: {stop: true, accel_mps2: 3.0}}
)"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  double cut_time = -1;
  for (int i = 1; i <= 800; ++i) {
    runner.Step(kDt, EgoAt(i * kDt, 1.0, 0.3));
    if (cut_time < 0 && runner.fired_events().size() >= 2) cut_time = runner.time_s();
  }
  EXPECT_THAT(runner.fired_events(), ElementsAre("cutter/pass", "cutter/cut", "cutter/brake"));
  const AgentState& cutter = runner.agents()[0];
  EXPECT_NEAR(cutter.pose.y, LaneY(0), 1e-6) << "did not end in the ego's lane";
  EXPECT_EQ(cutter.speed_mps, 0.0);
  EXPECT_GT(cut_time, 0.5);
}

TEST(ScenarioRunner, EgoRunningIntoAStoppedAgentIsOneCollision) {
  ScenarioRunner runner(FromYaml("  - {id: parked, start: {road: avenue, lane: 0, s_m: 3.0}, speed_mps: 0.0}\n"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  for (int i = 1; i <= 1000; ++i) runner.Step(kDt, EgoAt(i * kDt, 1.0, 0.5));
  ASSERT_EQ(runner.collisions().size(), 1U);
  EXPECT_EQ(runner.collisions()[0].first, "ego");
  EXPECT_EQ(runner.collisions()[0].other, "parked");
  // The ego's front is its rear axle + footprint offset + half length ahead of x = 1 + 0.5 t;
  // it meets the parked car's rear at 3 - 0.32 / 2 when t = (2.84 - 1 - front) / 0.5.
  const vehicle::VehicleParams params;
  const double front = params.footprint_center_offset_m + params.length_m / 2;
  const double contact_s = (3.0 - 0.32 / 2 - 1.0 - front) / 0.5;
  EXPECT_NEAR(runner.collisions()[0].time_s, contact_s, 2 * kDt);
}

TEST(ScenarioRunner, TimeToCollisionTriggerFiresBeforeContact) {
  ScenarioRunner runner(FromYaml(R"(  - id: lead
    start: {road: avenue, lane: 0, s_m: 4.0}
    speed_mps: 0.0
    events:
      - {id: flee, when: {ttc_below_s: 2.0}, do: {set_speed_mps: 1.0, accel_mps2: 5.0}}
)"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  for (int i = 1; i <= 1000; ++i) runner.Step(kDt, EgoAt(i * kDt, 1.0, 0.5));
  EXPECT_THAT(runner.fired_events(), ElementsAre("lead/flee"));
  EXPECT_TRUE(runner.collisions().empty());
}

TEST(ScenarioRunner, PedestrianWalksItsWaypoints) {
  ScenarioRunner runner(FromYaml("  - {id: walker, kind: pedestrian, waypoints: [{xy: [8, -2]}, {xy: [8, 2]}], speed_mps: 0.5}\n"),
                        World(), vehicle::VehicleParams{}, kFirstAgent);
  for (int i = 1; i <= 400; ++i) runner.Step(kDt, EgoAt(i * kDt, -5.0));
  // 4 s at 0.5 m/s along a 4 m path from (8, -2) northwards: at (8, 0).
  EXPECT_NEAR(runner.agents()[0].pose.x, 8.0, 1e-9);
  EXPECT_NEAR(runner.agents()[0].pose.y, 0.0, 1e-6);
  EXPECT_NEAR(runner.agents()[0].pose.yaw, M_PI / 2, 1e-9);
}

TEST(ScenarioRunner, SameInputsGiveIdenticalTrajectories) {
  const std::string agents = "  - {id: car, start: {road: avenue, lane: 1, s_m: 0.0}, speed_mps: 0.7, obeys_lights: true}\n";
  ScenarioRunner a(FromYaml(agents), World(), vehicle::VehicleParams{}, kFirstAgent);
  ScenarioRunner b(FromYaml(agents), World(), vehicle::VehicleParams{}, kFirstAgent);
  for (int i = 1; i <= 700; ++i) {
    a.Step(kDt, EgoAt(i * kDt));
    b.Step(kDt, EgoAt(i * kDt));
    ASSERT_EQ(a.agents()[0].pose.x, b.agents()[0].pose.x);
    ASSERT_EQ(a.agents()[0].pose.y, b.agents()[0].pose.y);
  }
}

TEST(ScenarioRunner, RejectsNonPositiveTimeSteps) {
  ScenarioRunner runner(FromYaml("  - {id: car, start: {road: avenue, lane: 1, s_m: 0.0}}\n"), World(),
                        vehicle::VehicleParams{}, kFirstAgent);
  EXPECT_THROW(runner.Step(0.0, EgoAt(0)), std::invalid_argument);
  EXPECT_THROW(runner.Step(-1.0, EgoAt(0)), std::invalid_argument);
}

}  // namespace
}  // namespace svr::scenario
