// EpisodeMonitor: paved area, road exits per excursion, collisions with the TTC before them,
// distance, missed turns and the outcome's verdict.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "svr/scenario/episode_monitor.h"
#include "svr/world/world_loader.h"

namespace svr::scenario {
namespace {

using ::testing::HasSubstr;

const world::World& Mocam() {
  static const world::World world = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  return world;
}

Route Avenue() { return Route(Mocam(), {{"main_ew", 0}}, {{"main_ew", 0}, 1.4}); }

vehicle::VehicleState At(double x, double y, double yaw = 0, double speed = 0.5) {
  vehicle::VehicleState state;
  state.x = x;
  state.y = y;
  state.yaw = yaw;
  state.speed = speed;
  return state;
}

TEST(PavedArea, RoadsAndSquaresArePavedBlocksAreNot) {
  const PavedArea paved(Mocam());
  EXPECT_EQ(paved.OutsideDistance({-5.0, -0.675}), 0);  // main_ew lane 0
  EXPECT_EQ(paved.OutsideDistance({-2.5, 0.85}), 0);    // inside x_west's square
  EXPECT_EQ(paved.OutsideDistance({6.9, 3.9}), 0);      // the ring's north-east corner
  // The middle of the south block: 1.1 m from the avenue's edge (y = -0.9), farther from the rest.
  EXPECT_NEAR(paved.OutsideDistance({0.0, -2.0}), 1.1, 1e-9);
  // Just past the avenue's south edge.
  EXPECT_NEAR(paved.OutsideDistance({0.0, -0.93}), 0.03, 1e-9);
}

TEST(EpisodeMonitor, CountsEachExcursionOffTheRoadOnce) {
  EpisodeMonitor monitor(Mocam(), Avenue(), vehicle::VehicleParams{});
  double t = 0;
  // Lane 0 centre (y = -0.675), then drift south until the right side (0.11 m from the rear
  // axle line) is 5 cm past the edge (y = -0.9), back, and out again.
  const std::vector<double> ys{-0.675, -0.70, -0.80, -0.85, -0.80, -0.675, -0.85, -0.86, -0.675};
  double x = -5.6;
  for (const double y : ys) {
    monitor.Update(t, At(x, y), {}, {});
    t += 0.1;
    x += 0.05;
  }
  ASSERT_EQ(monitor.road_exits().size(), 2U);
  EXPECT_NEAR(monitor.road_exits()[0].start_s, 0.3, 1e-9);  // y = -0.85: corner 0.06 m off
  EXPECT_NEAR(monitor.road_exits()[0].max_outside_m, 0.06, 1e-9);
  EXPECT_NEAR(monitor.road_exits()[0].end_s, 0.4, 1e-9);    // y = -0.80: 0.01 m off, within 2 cm
  EXPECT_NEAR(monitor.road_exits()[1].max_outside_m, 0.07, 1e-9);
  const EpisodeOutcome outcome = monitor.Outcome(0.0);
  EXPECT_FALSE(outcome.passed);
  EXPECT_EQ(outcome.road_exits, 2);
  EXPECT_THAT(outcome.reason, HasSubstr("left the road at 0.3 s"));
  EXPECT_NEAR(outcome.distance_m, 0.9, 0.05);
}

TEST(EpisodeMonitor, RecordsCollisionsWithTheTimeToCollisionSeenBefore) {
  EpisodeMonitor monitor(Mocam(), Avenue(), vehicle::VehicleParams{});
  AgentState agent;
  agent.id = "cutter";
  std::vector<Collision> collisions;
  const double ttcs[] = {3.0, 1.2, 0.4, 0.1};
  double t = 0;
  double x = -5.6;
  for (const double ttc : ttcs) {
    agent.time_to_collision_s = ttc;
    agent.ego_distance_m = ttc * 0.5;
    monitor.Update(t, At(x, -0.675), {agent}, collisions);
    t += 0.1;
    x += 0.05;
  }
  collisions.push_back({t, "ego", "cutter"});
  collisions.push_back({t, "cutter", "lead"});  // agent-agent: not the ego's
  collisions.push_back({t, "ego", "tree_8"});
  agent.ego_distance_m = 0;
  monitor.Update(t, At(x, -0.675), {agent}, collisions);
  ASSERT_EQ(monitor.collisions().size(), 2U);
  EXPECT_EQ(monitor.collisions()[0].other, "cutter");
  EXPECT_TRUE(monitor.collisions()[0].with_agent);
  EXPECT_DOUBLE_EQ(monitor.collisions()[0].min_ttc_before_s, 0.1);
  EXPECT_EQ(monitor.collisions()[1].other, "tree_8");
  EXPECT_FALSE(monitor.collisions()[1].with_agent);
  EXPECT_DOUBLE_EQ(monitor.min_ttc_s(), 0.1);
  EXPECT_DOUBLE_EQ(monitor.min_gap_m(), 0);
  const EpisodeOutcome outcome = monitor.Outcome(0.0);
  EXPECT_EQ(outcome.collisions, 2);
  EXPECT_THAT(outcome.reason, HasSubstr("collision with cutter at 0.4 s"));
}

// The twin's runner and the physical world see one contact with a physical agent at slightly
// different times: one collision. A physical contact with a wall the twin never saw counts.
TEST(EpisodeMonitor, MergesTheTwinsAndThePhysicalWorldsViewOfOneContact) {
  EpisodeMonitor monitor(Mocam(), Avenue(), vehicle::VehicleParams{});
  AgentState agent;
  agent.id = "cutter";
  agent.physical = true;
  agent.time_to_collision_s = 0.3;
  std::vector<Collision> collisions;
  std::vector<PhysicalContact> contacts;
  monitor.Update(0.0, At(-5.6, -0.675), {agent}, collisions);
  // The physical world reports it first (physics rate), the twin's runner 0.05 s later (one
  // control period): within the 0.5 s window, so once, judged by the physical world.
  contacts.push_back({0.10, "cutter", 0.4});
  monitor.UpdatePhysicalContacts(contacts);
  collisions.push_back({0.15, "ego", "cutter"});
  monitor.Update(0.15, At(-5.55, -0.675, 0, 0), {agent}, collisions);
  monitor.UpdatePhysicalContacts(contacts);
  // A wall the twin did not report, and the same cutter 2 s later: two more.
  contacts.push_back({1.0, "wall_3", 0.5});
  contacts.push_back({2.2, "cutter", 0.3});
  monitor.UpdatePhysicalContacts(contacts);
  ASSERT_EQ(monitor.collisions().size(), 3U);
  EXPECT_TRUE(monitor.collisions()[0].physical);
  EXPECT_TRUE(monitor.collisions()[0].with_agent);
  EXPECT_DOUBLE_EQ(monitor.collisions()[0].ego_speed_mps, 0.4);  // before the contact, not after it
  EXPECT_DOUBLE_EQ(monitor.collisions()[0].min_ttc_before_s, 0.3);
  EXPECT_FALSE(monitor.collisions()[1].with_agent);
  const EpisodeOutcome outcome = monitor.Outcome(0.0);
  EXPECT_EQ(outcome.collisions, 3);
  EXPECT_EQ(outcome.physical_collisions, 3);
  EXPECT_FALSE(outcome.passed);
  EXPECT_THAT(outcome.reason, HasSubstr("collision with wall_3 at 1 s (physical world)"));
}

AgentState AgentAt(const std::string& id, double x, double y, double yaw, double gap_m) {
  AgentState agent;
  agent.id = id;
  agent.footprint = {Eigen::Vector2d(x, y), yaw, 0.2, 0.1};  // 0.4 m x 0.2 m
  agent.ego_distance_m = gap_m;
  return agent;
}

TEST(LeadsEgo, OnlyWhatIsAheadAcrossTheEgosWidth) {
  const vehicle::VehicleParams params;
  const vehicle::VehicleState ego = At(0, 0, 0);
  EXPECT_TRUE(LeadsEgo(AgentAt("lead", 1.0, 0.0, 0.0, 0.5), ego, params));
  EXPECT_TRUE(LeadsEgo(AgentAt("offset", 1.0, 0.2, 0.0, 0.5), ego, params));   // 0.11 + 0.1 > 0.2
  EXPECT_FALSE(LeadsEgo(AgentAt("next_lane", 1.0, 0.3, 0.0, 0.5), ego, params));
  EXPECT_FALSE(LeadsEgo(AgentAt("behind", -1.0, 0.0, 0.0, 0.5), ego, params));
  // Crossing: its length lies across the ego's heading.
  EXPECT_TRUE(LeadsEgo(AgentAt("crossing", 1.0, 0.25, M_PI / 2, 0.5), ego, params));
  // The ego's frame turns with it: heading north, an agent to the east is beside it.
  EXPECT_FALSE(LeadsEgo(AgentAt("beside", 1.0, 0.0, 0.0, 0.5), At(0, 0, M_PI / 2), params));
}

TEST(EpisodeMonitor, TimeGapIsGapOverSpeedToALeaderWhileMoving) {
  EpisodeMonitor monitor(Mocam(), Avenue(), vehicle::VehicleParams{});
  const std::vector<Collision> none;
  monitor.Update(0.0, At(-5.6, -0.675, 0, 0.5), {AgentAt("lead", -4.6, -0.675, 0, 0.6)}, none);  // 1.2 s
  monitor.Update(0.1, At(-5.55, -0.675, 0, 0.0), {AgentAt("lead", -4.6, -0.675, 0, 0.1)}, none);  // standing
  monitor.Update(0.2, At(-5.5, -0.675, 0, 0.5), {AgentAt("side", -4.6, 0.675, 0, 0.2)}, none);   // other lane
  EXPECT_DOUBLE_EQ(monitor.min_time_gap_s(), 1.2);
  EXPECT_DOUBLE_EQ(monitor.agents().at("lead").min_time_gap_s, 1.2);
  EXPECT_TRUE(std::isinf(monitor.agents().at("side").min_time_gap_s));
  monitor.Update(0.3, At(-5.45, -0.675, 0, 0.4), {AgentAt("lead", -4.6, -0.675, 0, 0.2)}, none);
  EXPECT_DOUBLE_EQ(monitor.Outcome(0.0).min_time_gap_s, 0.5);
}

TEST(EpisodeMonitor, PassesAClearDriveThatProgressedEnoughAndFailsOneThatDidNot) {
  EpisodeMonitor monitor(Mocam(), Avenue(), vehicle::VehicleParams{});
  double t = 0;
  for (double x = -5.6; x <= -3.6; x += 0.01) {
    monitor.Update(t, At(x, -0.675), {}, {});
    t += 0.02;
  }
  EXPECT_TRUE(monitor.Outcome(1.9).passed) << monitor.Outcome(1.9).reason;
  const EpisodeOutcome short_of = monitor.Outcome(2.5);
  EXPECT_FALSE(short_of.passed);
  EXPECT_THAT(short_of.reason, HasSubstr("less than 2.5 m"));
}

TEST(EpisodeMonitor, ReportsAMissedTurn) {
  const Route turns(Mocam(), {{"main_ew", 1}, {"west_ns", 1}}, {{"main_ew", 1}, 1.4});
  EpisodeMonitor monitor(Mocam(), turns, vehicle::VehicleParams{});
  double t = 0;
  for (double x = -5.6; x <= 0; x += 0.01) {
    monitor.Update(t, At(x, -0.225), {}, {});
    t += 0.02;
  }
  const EpisodeOutcome outcome = monitor.Outcome(0.0);
  EXPECT_EQ(outcome.missed_turns, 1);
  EXPECT_EQ(outcome.road_exits, 0);
  EXPECT_THAT(outcome.reason, HasSubstr("missed the turn at x_west"));
}

TEST(EpisodeMonitorConfig, RejectsABadTolerance) {
  EpisodeMonitorConfig config;
  config.road_exit_tolerance_m = -1;
  try {
    EpisodeMonitor(Mocam(), Avenue(), vehicle::VehicleParams{}, config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("road_exit_tolerance_m must be in [0, 0.5], got -1"));
  }
}

}  // namespace
}  // namespace svr::scenario
