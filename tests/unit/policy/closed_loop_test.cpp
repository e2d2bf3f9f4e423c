// Closed loops without DDS: BicycleModel + ScenarioRunner + a policy + EpisodeMonitor on every
// shipped scenario of both worlds and the turn route. The expert must pass each one; a blind
// cruise must crash in the cut-ins (so the scenarios are dangerous and the monitor sees it).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "svr/policy/expert_driver.h"
#include "svr/policy/policy.h"
#include "svr/scenario/episode_monitor.h"
#include "svr/scenario/route.h"
#include "svr/scenario/scenario.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world_loader.h"

namespace svr::policy {
namespace {

constexpr double kSimDt = 0.01;      // s: vehicle model and scenario runner at 100 Hz
constexpr int kPolicyEvery = 5;      // policy at 20 Hz, its command held in between
constexpr world::InstanceId kFirstAgent = 1000;  // above every static object's id

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }

struct Episode {
  scenario::EpisodeOutcome outcome;
  std::vector<scenario::CollisionRecord> collisions;
  std::vector<std::string> fired;
  std::vector<scenario::HighLevelCommand> commands;  // every distinct command in order
  /// Stop lines with a light the ego's front bumper crossed, and the light's state then.
  std::vector<std::pair<std::string, world::LightState>> crossed;
  /// Time the ego stood still (< 1 cm/s) within 0.3 m before a stop line whose light was red.
  double stood_at_red_s = 0;
  std::vector<std::string> reasons;  // every distinct decision reason in order
};

// Runs `file` against its twin world with the policy `policy_name` to the scenario's end.
Episode RunEpisode(const std::string& file, const std::string& policy_name, double min_progress_m) {
  const auto [world_path, physical_path] = scenario::ScenarioWorldPaths(file);
  (void)physical_path;
  const world::World world = world::LoadWorld(world_path);
  const scenario::Scenario spec = scenario::LoadScenario(file, world);
  const vehicle::VehicleParams params;
  const vehicle::BicycleModel model(params);
  vehicle::VehicleState ego = scenario::ScenarioRunner::InitialEgoState(spec, world, params);
  ego.speed = spec.ego.speed_mps;
  const scenario::Route route(world, spec.ego.route, spec.ego.start);
  scenario::ScenarioRunner runner(spec, world, params, kFirstAgent);
  PolicyContext context;
  context.route = &route;
  context.params = params;
  context.target_speed_mps = spec.ego.target_speed_mps;
  const std::unique_ptr<Policy> policy = MakePolicy(policy_name, context);
  scenario::EpisodeMonitor monitor(world, route, params);
  Episode episode;
  DriveDecision decision;
  const double front_m = params.footprint_center_offset_m + params.length_m / 2;
  double front_s = route.start_s() + front_m;  // unwrapped
  for (int step = 0; !runner.finished(); ++step) {
    if (step % kPolicyEvery == 0) {
      PolicyInput input;
      input.time_s = runner.time_s();
      input.ego_pose = {ego.x, ego.y, ego.yaw};
      input.ego_speed_mps = ego.speed;
      input.obstacles = ObstaclesFrom(runner.agents());
      for (const world::TrafficLight& light : world.traffic_lights) input.lights[light.id] = runner.LightStateOf(light.id);
      decision = policy->Decide(input);
      if (episode.commands.empty() || episode.commands.back() != decision.command) {
        episode.commands.push_back(decision.command);
      }
      const std::string reason = decision.reason.substr(0, decision.reason.find(" gap"));
      if (episode.reasons.empty() || episode.reasons.back() != reason) episode.reasons.push_back(reason);
    }
    ego = model.Step(ego, decision.actuators, kSimDt);
    runner.Step(kSimDt, ego);
    monitor.Update(runner.time_s(), ego, runner);
    // The front bumper against the route's stop lines.
    const double next_front_s = monitor.progress().s() + front_m;
    for (const scenario::RouteStop& stop : route.stops()) {
      if (stop.traffic_light.empty()) continue;
      const world::LightState state = runner.LightStateOf(stop.traffic_light);
      const double length = route.closed() ? route.Length() : 0.0;
      for (int lap = 0; lap < (route.closed() ? 3 : 1); ++lap) {
        const double line = stop.s_m + lap * length;
        if (front_s < line && next_front_s >= line) episode.crossed.emplace_back(stop.stop_line, state);
        if (state == world::LightState::kRed && ego.speed < 0.01 && line - next_front_s >= 0 && line - next_front_s < 0.3) {
          episode.stood_at_red_s += kSimDt;
        }
      }
    }
    front_s = next_front_s;
  }
  episode.outcome = monitor.Outcome(min_progress_m);
  episode.collisions = monitor.collisions();
  episode.fired = runner.fired_events();
  std::printf("%-24s %-7s passed=%d progress=%.2f m distance=%.2f m min_ttc=%.2f s min_gap=%.3f m collisions=%d "
              "exits=%d missed=%d %s\n",
              spec.name.c_str(), policy_name.c_str(), episode.outcome.passed, episode.outcome.progress_m,
              episode.outcome.distance_m, episode.outcome.min_ttc_s, episode.outcome.min_gap_m,
              episode.outcome.collisions, episode.outcome.road_exits, episode.outcome.missed_turns,
              episode.outcome.reason.c_str());
  std::string reasons;
  for (const std::string& r : episode.reasons) reasons += r + " | ";
  std::printf("  stood at red %.2f s; reasons: %s\n", episode.stood_at_red_s, reasons.substr(0, 600).c_str());
  return episode;
}

struct Case {
  const char* file;
  double min_progress_m;  // the expert must get at least this far along its route
  double min_red_wait_s;  // the ego itself must stand at a red stop line at least this long
};

// Progress bounds: what the scenario's story leaves room for at 0.5 m/s, with margin (each
// file's header works out the waits).
const Case kCases[] = {
    {"car_following.yaml", 7.0, 0.0},      // waits ~10 s behind the lead at x_east, then drives on
    {"cut_in.yaml", 6.0, 0.0},             // stops for the cutter, then follows it
    {"red_light.yaml", 6.0, 0.0},          // yields to the violator
    {"agx_car_following.yaml", 6.0, 0.0},  // waits ~6 s behind the lead at stop_east
    {"agx_cut_in.yaml", 4.5, 0.0},         // follows the slow cutter, stands behind it 3 s
    {"agx_red_light.yaml", 3.5, 1.0},      // stands ~1.4 s at the red, then for the violator
    {"turns.yaml", 14.0, 0.0},             // no traffic: two turns and the ring
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class ExpertClosedLoop : public ::testing::TestWithParam<Case> {};

TEST_P(ExpertClosedLoop, NoCollisionNoRoadExitNoMissedTurnAndProgresses) {
  const Case& c = GetParam();
  const Episode episode = RunEpisode(Shipped(c.file), "expert", c.min_progress_m);
  EXPECT_TRUE(episode.outcome.passed) << c.file << ": " << episode.outcome.reason;
  EXPECT_EQ(episode.outcome.collisions, 0) << episode.outcome.reason;
  EXPECT_EQ(episode.outcome.road_exits, 0) << episode.outcome.reason;
  EXPECT_EQ(episode.outcome.missed_turns, 0) << episode.outcome.reason;
  EXPECT_GE(episode.outcome.progress_m, c.min_progress_m);
  // It never ran a red light.
  for (const auto& [line, state] : episode.crossed) EXPECT_NE(state, world::LightState::kRed) << "ran the red at " << line;
  EXPECT_GE(episode.stood_at_red_s, c.min_red_wait_s) << c.file;
  // Every scripted event happened: the story was told, not skipped.
  const scenario::Scenario spec = [&] {
    const auto paths = scenario::ScenarioWorldPaths(Shipped(c.file));
    return scenario::LoadScenario(Shipped(c.file), world::LoadWorld(paths.first));
  }();
  std::size_t events = 0;
  for (const scenario::AgentSpec& agent : spec.agents) events += agent.events.size();
  EXPECT_EQ(episode.fired.size(), events) << c.file;
}

INSTANTIATE_TEST_SUITE_P(Shipped, ExpertClosedLoop, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           return name;
                         });

TEST(TurnRoute, ExpertGetsRightThenLeftThenStraightCommands) {
  const Episode episode = RunEpisode(Shipped("turns.yaml"), "expert", 14.0);
  using scenario::HighLevelCommand;
  // The sequence of distinct commands: lane following, right at x_west, lane following, left
  // at t_southwest, then straight through the ring's T junctions.
  ASSERT_GE(episode.commands.size(), 5U);
  EXPECT_EQ(episode.commands[0], HighLevelCommand::kFollowLane);
  EXPECT_EQ(episode.commands[1], HighLevelCommand::kRight);
  EXPECT_EQ(episode.commands[2], HighLevelCommand::kFollowLane);
  EXPECT_EQ(episode.commands[3], HighLevelCommand::kLeft);
  EXPECT_EQ(episode.commands[4], HighLevelCommand::kFollowLane);
  EXPECT_THAT(episode.commands, ::testing::Contains(HighLevelCommand::kStraight));
}

class BlindCruise : public ::testing::TestWithParam<const char*> {};

TEST_P(BlindCruise, RunsIntoTheCutter) {
  const Episode episode = RunEpisode(Shipped(GetParam()), "cruise", 0.0);
  ASSERT_FALSE(episode.collisions.empty()) << GetParam() << ": the blind cruise did not collide";
  EXPECT_EQ(episode.collisions.front().other, "cutter");
  EXPECT_TRUE(episode.collisions.front().with_agent);
  EXPECT_FALSE(episode.outcome.passed);
}

INSTANTIATE_TEST_SUITE_P(CutIns, BlindCruise, ::testing::Values("cut_in.yaml", "agx_cut_in.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace svr::policy
