// Closed loops in the harness (svr::eval::ClosedLoop: the physical world, the agents, a policy
// and the episode monitor) on every shipped scenario of both worlds and the turn route. The
// expert must pass each one; a blind cruise must crash in the cut-ins (so the scenarios are
// dangerous and the monitor sees it). And the harness's own contract: determinism, the rest,
// its config checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include "svr/eval/closed_loop.h"
#include "svr/world/world_loader.h"

namespace svr::eval {
namespace {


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
  std::vector<sim::ContactEvent> contacts;  // the physical world's
  std::size_t physical_agents = 0;          // in the physical world
  std::size_t events = 0;                   // scripted in the scenario
};

// Runs `file` in the harness with the policy `policy_name` to the scenario's end, the robot
// starting at the scenario's ego speed.
Episode RunEpisode(const std::string& file, const std::string& policy_name, double min_progress_m,
                   const PolicyDelay& delay = {}, bool agents_physical = false) {
  LoopConfig config;
  config.agents_physical = agents_physical;
  config.scenario_path = file;
  config.sim = LoopConfig::TruthOnly();
  config.start_at_rest = false;
  config.driver = policy_name;
  config.policy_delay = delay;
  ClosedLoop loop(config);
  const scenario::Route& route = loop.route();
  const vehicle::VehicleParams& params = loop.params();
  const double dt_s = 1.0 / config.control_rate_hz;
  Episode episode;
  const double front_m = params.footprint_center_offset_m + params.length_m / 2;
  double front_s = route.start_s() + front_m;  // unwrapped
  while (loop.Step()) {
    const policy::DriveDecision& decision = loop.decision();
    if (episode.commands.empty() || episode.commands.back() != decision.command) {
      episode.commands.push_back(decision.command);
    }
    const std::string reason = decision.reason.substr(0, decision.reason.find(" gap"));
    if (episode.reasons.empty() || episode.reasons.back() != reason) episode.reasons.push_back(reason);
    const vehicle::VehicleState ego = loop.ego_in_twin();
    // The front bumper against the route's stop lines.
    const double next_front_s = loop.monitor().progress().s() + front_m;
    for (const scenario::RouteStop& stop : route.stops()) {
      if (stop.traffic_light.empty()) continue;
      const world::LightState state = loop.runner().LightStateOf(stop.traffic_light);
      const double length = route.closed() ? route.Length() : 0.0;
      for (int lap = 0; lap < (route.closed() ? 3 : 1); ++lap) {
        const double line = stop.s_m + lap * length;
        if (front_s < line && next_front_s >= line) episode.crossed.emplace_back(stop.stop_line, state);
        if (state == world::LightState::kRed && ego.speed < 0.01 && line - next_front_s >= 0 && line - next_front_s < 0.3) {
          episode.stood_at_red_s += dt_s;
        }
      }
    }
    front_s = next_front_s;
  }
  episode.outcome = loop.monitor().Outcome(min_progress_m);
  episode.collisions = loop.monitor().collisions();
  episode.fired = loop.runner().fired_events();
  episode.contacts = loop.physical_sim().contacts();
  episode.physical_agents = loop.physical_sim().agent_count();
  for (const scenario::AgentSpec& agent : loop.scenario().agents) episode.events += agent.events.size();
  const scenario::Scenario& spec = loop.scenario();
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
    {"turns_east.yaml", 14.0, 1.0},        // turns.yaml turned by 180 deg; a red light first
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
  // Its actions are safe labels: a second of time to collision and of headway to any leader.
  EXPECT_GE(episode.outcome.min_ttc_s, 1.0) << c.file;
  EXPECT_GE(episode.outcome.min_time_gap_s, 1.0) << c.file;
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

// As on a loaded machine over DDS: the expert sees the world 0.2 s late and decides at 10 Hz.
// Its labels must stay safe anyway.
TEST_P(ExpertClosedLoop, SeeingLateAndDecidingLessOftenKeepsTheMargins) {
  const Case& c = GetParam();
  const Episode episode = RunEpisode(Shipped(c.file), "expert", c.min_progress_m, PolicyDelay{0.2, 2});
  EXPECT_EQ(episode.outcome.collisions, 0) << episode.outcome.reason;
  EXPECT_EQ(episode.outcome.road_exits, 0) << episode.outcome.reason;
  EXPECT_GE(episode.outcome.progress_m, c.min_progress_m);
  EXPECT_GE(episode.outcome.min_ttc_s, 1.0) << c.file;
  EXPECT_GE(episode.outcome.min_time_gap_s, 1.0) << c.file;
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

// The paper's Table II protocol: the cut-in's car is a physical obstacle (in the physical
// world, seen by its sensors, absent from the twin). The privileged expert still reads it and
// must pass as with a virtual cutter; a blind cruise must hit it, and the physical world must
// report and stop that.
class PhysicalCutIn : public ::testing::TestWithParam<const char*> {};

TEST_P(PhysicalCutIn, ExpertAvoidsThePhysicalCutter) {
  const Episode episode = RunEpisode(Shipped(GetParam()), "expert", 4.5, {}, /*agents_physical=*/true);
  EXPECT_EQ(episode.physical_agents, 1U);
  EXPECT_TRUE(episode.outcome.passed) << episode.outcome.reason;
  EXPECT_EQ(episode.outcome.collisions, 0) << episode.outcome.reason;
  EXPECT_TRUE(episode.contacts.empty());
  EXPECT_GE(episode.outcome.min_ttc_s, 1.0);
  EXPECT_EQ(episode.fired.size(), episode.events);  // the story was told
}

TEST_P(PhysicalCutIn, BlindCruiseHitsThePhysicalCutterAndIsStopped) {
  const Episode episode = RunEpisode(Shipped(GetParam()), "cruise", 0.0, {}, /*agents_physical=*/true);
  ASSERT_FALSE(episode.contacts.empty()) << "the blind cruise did not touch the physical cutter";
  EXPECT_EQ(episode.contacts.front().other, "cutter");
  EXPECT_TRUE(episode.contacts.front().with_agent);
  EXPECT_TRUE(episode.contacts.front().stopped);
  EXPECT_GT(episode.contacts.front().ego_speed_mps, 0.1);
  ASSERT_FALSE(episode.collisions.empty());
  EXPECT_EQ(episode.collisions.front().other, "cutter");
  EXPECT_TRUE(episode.collisions.front().with_agent);
  EXPECT_GE(episode.outcome.physical_collisions, 1);
  EXPECT_FALSE(episode.outcome.passed);
}

INSTANTIATE_TEST_SUITE_P(CutIns, PhysicalCutIn, ::testing::Values("cut_in.yaml", "agx_cut_in.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

// Two loops of one config drive the same trajectory, bit for bit (with sensor noise on).
TEST(ClosedLoop, SameConfigSameTrajectory) {
  const auto run = [] {
    LoopConfig config;
    config.scenario_path = Shipped("cut_in.yaml");
    config.duration_s = 4;
    config.sim.camera.enabled = false;
    ClosedLoop loop(config);
    std::vector<double> trace;
    while (loop.Step()) {
      const vehicle::VehicleState ego = loop.ego_in_twin();
      trace.insert(trace.end(), {ego.x, ego.y, ego.yaw, ego.speed});
    }
    return trace;
  };
  const std::vector<double> a = run();
  ASSERT_EQ(a.size(), 4U * 80U);  // 4 s at 20 Hz
  EXPECT_EQ(a, run());
}

// While resting the robot stands braked and the scenario has not started.
TEST(ClosedLoop, RestsBrakedBeforeTheScenarioStarts) {
  LoopConfig config;
  config.scenario_path = Shipped("cut_in.yaml");
  config.sim = LoopConfig::TruthOnly();
  config.rest_s = 1.0;
  config.duration_s = 2.0;
  ClosedLoop loop(config);
  ASSERT_TRUE(loop.Step());
  const vehicle::VehicleState start = loop.ego_in_twin();
  while (loop.time_s() < 0.95) ASSERT_TRUE(loop.Step());
  EXPECT_TRUE(loop.resting());
  EXPECT_EQ(loop.runner().time_s(), 0.0);
  EXPECT_NEAR(loop.ego_in_twin().x, start.x, 1e-9);
  EXPECT_NEAR(loop.ego_in_twin().y, start.y, 1e-9);
  while (loop.Step()) {
  }
  EXPECT_FALSE(loop.resting());
  EXPECT_NEAR(loop.time_s(), 3.0, 1e-9);           // rest + duration
  EXPECT_NEAR(loop.runner().time_s(), 2.0, 0.051);  // the agents ran for the duration only
  EXPECT_GT(loop.monitor().distance_m(), 0.1);      // and the expert drove
}

TEST(ClosedLoop, ADelayedDriverDrivesDifferentlyButDeterministically) {
  const auto final_x = [](const PolicyDelay& delay) {
    LoopConfig config;
    config.scenario_path = Shipped("cut_in.yaml");
    config.sim = LoopConfig::TruthOnly();
    config.start_at_rest = false;
    config.duration_s = 11;  // through the cut-in and the cutter's stop
    config.policy_delay = delay;
    ClosedLoop loop(config);
    while (loop.Step()) {
    }
    return std::make_pair(loop.ego_in_twin().x, loop.monitor().min_time_gap_s());
  };
  const auto on_time = final_x({});
  const auto late = final_x({0.2, 2});
  EXPECT_NE(on_time.first, late.first);
  EXPECT_LT(late.second, on_time.second);  // seeing late costs headway
  EXPECT_EQ(late, final_x({0.2, 2}));
}

// Recovery data: perturbed, the robot leaves the lane centre and the expert steers it back,
// without leaving the road; the label is the expert's correction, not the steer applied.
TEST(ClosedLoop, SteeringNoisePushesTheRobotOffCentreAndTheLabelIsTheCorrection) {
  struct Drive {
    double max_off_centre_m = 0;
    double max_label_difference = 0;
    int road_exits = 0;
  };
  const auto drive = [](std::optional<SteeringNoiseConfig> noise) {
    LoopConfig config;
    config.scenario_path = Shipped("turns.yaml");
    config.sim = LoopConfig::TruthOnly();
    config.start_at_rest = false;
    config.steering_noise = noise;
    ClosedLoop loop(config);
    Drive result;
    double s = loop.route().start_s();
    while (loop.Step()) {
      const vehicle::VehicleState ego = loop.ego_in_twin();
      const world::PathProjection on = loop.route().ProjectNear({ego.x, ego.y}, s, 0.5, 1.5);
      s = on.s_m;
      result.max_off_centre_m = std::max(result.max_off_centre_m, std::abs(on.lateral_m));
      result.max_label_difference = std::max(result.max_label_difference,
                                             std::abs(loop.decision().actuators.steer - loop.label().actuators.steer));
    }
    result.road_exits = loop.monitor().Outcome(0.0).road_exits;
    return result;
  };
  const Drive clean = drive(std::nullopt);
  EXPECT_EQ(clean.max_label_difference, 0);
  EXPECT_EQ(clean.road_exits, 0);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SteeringNoiseConfig noise;
    noise.seed = seed;
    const Drive noisy = drive(noise);
    EXPECT_GT(noisy.max_label_difference, 0.1) << "seed " << seed;
    EXPECT_GT(noisy.max_off_centre_m, clean.max_off_centre_m + 0.02)
        << "seed " << seed << ": clean " << clean.max_off_centre_m << " m, noisy " << noisy.max_off_centre_m << " m";
    EXPECT_EQ(noisy.road_exits, 0) << "seed " << seed;
  }
}

// Stop-and-go stops the robot where nothing asks for it, and the label stays the expert's:
// frames at standstill on an open road labelled with throttle (stop_and_go.h says why).
TEST(ClosedLoop, StopAndGoStandsTheRobotWhileTheLabelIsTheExpertsThrottle) {
  LoopConfig config;
  config.scenario_path = Shipped("turns.yaml");
  config.sim = LoopConfig::TruthOnly();
  config.steering_noise = SteeringNoiseConfig{};
  StopAndGoConfig stops;
  stops.events_per_s = 0.3;
  stops.seed = 3;
  config.stop_and_go = stops;
  ClosedLoop loop(config);
  double standing_with_throttle_label_s = 0;
  bool moved_after = false;
  while (loop.Step()) {
    if (loop.resting()) continue;
    const bool standing = std::abs(loop.ego_in_twin().speed) < 0.02;
    if (standing && loop.decision().actuators.brake > 0 && loop.label().actuators.throttle > 0.2) {
      standing_with_throttle_label_s += 1.0 / config.control_rate_hz;
    }
    if (standing_with_throttle_label_s > 0 && loop.ego_in_twin().speed > 0.3) moved_after = true;
  }
  EXPECT_GT(standing_with_throttle_label_s, 1.0);
  EXPECT_TRUE(moved_after) << "the expert starts again after a stop";
  EXPECT_TRUE(loop.monitor().Outcome(0.0).passed);
}

// The labels of a camera-only learner: told no light, the expert drives through the red it
// stops at otherwise (a near-side light is out of the camera's view at the stop line).
TEST(ClosedLoop, ExpertToldNoLightsDrivesThroughTheRed) {
  for (const bool sees_lights : {true, false}) {
    LoopConfig config;
    config.scenario_path = Shipped("turns.yaml");
    config.sim = LoopConfig::TruthOnly();
    config.duration_s = 14;
    config.driver_sees_lights = sees_lights;
    // Half the route's speed brings the ego to light_w_eb's stop line (x = -3.5) in its red
    // (7 to 16 s after the start, world file).
    config.edit_scenario = [](scenario::Scenario& scenario) { scenario.ego.target_speed_mps = 0.25; };
    ClosedLoop loop(config);
    double stood_s = 0, max_x = -1e9;
    while (loop.Step()) {
      if (loop.resting()) continue;
      if (loop.runner().time_s() > 2.0 && std::abs(loop.ego_in_twin().speed) < 0.01) stood_s += 1.0 / config.control_rate_hz;
      max_x = std::max(max_x, loop.ego_in_twin().x);
    }
    if (sees_lights) {
      EXPECT_GT(stood_s, 3.0) << "stops at the red";
      EXPECT_LT(max_x, -3.5) << "and stays before the stop line";
    } else {
      EXPECT_LT(stood_s, 0.5);
      EXPECT_GT(max_x, -3.2) << "drives into the junction";
    }
    EXPECT_TRUE(loop.monitor().Outcome(0.0).passed) << "sees lights " << sees_lights;
  }
}

TEST(LoopConfig, RejectsBadValuesNamingTheField) {
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  LoopConfig config;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("scenario_path is empty")));
  config.scenario_path = Shipped("cut_in.yaml");
  config.control_rate_hz = 0;
  EXPECT_THAT([&] { config.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("LoopConfig.control_rate_hz must be in [1, ")));
  config.control_rate_hz = 20;
  config.rest_s = std::nan("");
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("LoopConfig.rest_s")));
  config.rest_s = 0;
  config.duration_s = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("LoopConfig.duration_s")));
  config.duration_s = 0;
  config.sim.ground_truth.enabled = false;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("ground_truth")));
  config.sim.ground_truth.enabled = true;
  config.policy_delay.decide_every = 0;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("decide_every")));
  config.policy_delay = {};
  config.driver = "nobody";
  EXPECT_THAT([&] { ClosedLoop loop(config); }, ThrowsMessage<std::invalid_argument>(HasSubstr("nobody")));
}

TEST(ClosedLoop, MissingScenarioFileIsNamed) {
  LoopConfig config;
  config.scenario_path = "/nonexistent/scenario.yaml";
  EXPECT_THAT([&] { ClosedLoop loop(config); },
              ::testing::Throws<std::exception>(::testing::Property(&std::exception::what,
                                                                    ::testing::HasSubstr("/nonexistent/scenario.yaml"))));
}

}  // namespace
}  // namespace svr::eval
