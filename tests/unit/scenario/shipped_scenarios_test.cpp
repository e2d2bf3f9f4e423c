// The paper's three NHTSA pre-crash scenarios as shipped in deploy/scenarios/: each loads
// against mocam_city, twin and physical stand-in, and tells its story when run against a
// scripted ego that cruises along its start lane.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "svr/scenario/scenario.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/perturbation.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace svr::scenario {
namespace {

using ::testing::ElementsAreArray;
using ::testing::EndsWith;

constexpr double kDt = 0.02;  // s, runner and ego step: 50 Hz, a LIMO moves 1 cm per step
constexpr world::InstanceId kFirstAgent = 1000;  // above every static object of mocam_city
// The scripted ego stops dead when its body, stretched this far forward, would touch an agent.
constexpr double kEgoStopGapM = 0.3;
// A lane agent's centre stays on its lane's centre to rounding (it is a point of the lane's
// polyline); the physical world's lanes are rotated, so allow a little more than 1e-12.
constexpr double kOnLaneToleranceM = 1e-9;
// An agent waiting at a light stands within this of the stop line (the runner stops its front
// bumper 5 cm before the line; braking from speed lands it within a few centimetres of that).
constexpr double kAtStopLineM = 0.3;

std::string ShippedScenario(const std::string& name) {
  return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name;
}

// The worlds a scenario names, loaded once per file.
struct Worlds {
  world::World twin;
  world::World physical;
};

const Worlds& WorldsOf(const std::string& scenario_file) {
  static std::map<std::string, Worlds> cache;
  auto it = cache.find(scenario_file);
  if (it == cache.end()) {
    const auto [world_path, physical_path] = ScenarioWorldPaths(scenario_file);
    it = cache.emplace(scenario_file, Worlds{world::LoadWorld(world_path),
                                             world::LoadPhysicalWorld(world_path, physical_path)})
             .first;
  }
  return it->second;
}

// How far p_W lies outside the square of `intersection`, m (negative inside).
double OutsideSquare(const world::Intersection& intersection, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d d = p_W - intersection.center;
  const double c = std::cos(intersection.yaw);
  const double s = std::sin(intersection.yaw);
  const Eigen::Vector2d p_I(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return p_I.cwiseAbs().maxCoeff() - intersection.size_m / 2;
}

/// A light governing `lane` and the arc length of its stop line along the lane's travel path.
struct LightStop {
  const world::TrafficLight* light = nullptr;
  const world::StopLine* stop_line = nullptr;
  double s_m = 0;
};

std::vector<LightStop> LightStopsOn(const world::World& world, const world::LaneRef& lane) {
  const world::Road& road = *world.FindRoad(lane.road);
  const world::LanePath path = world::LaneTravelPath(road, lane.lane);
  std::vector<LightStop> stops;
  for (const world::TrafficLight& light : world.traffic_lights) {
    const world::StopLine& stop_line = *world.FindStopLine(light.stop_line);
    if (stop_line.road != road.id) continue;
    if (!stop_line.lanes.empty() &&
        std::find(stop_line.lanes.begin(), stop_line.lanes.end(), lane.lane) == stop_line.lanes.end()) {
      continue;
    }
    const world::StopLineSegment bar = world::StopLineGeometry(road, stop_line);
    stops.push_back({&light, &stop_line, path.Project((bar.left_W + bar.right_W) / 2).s_m});
  }
  return stops;
}

/// The ego of these tests: rear axle on the centre of its start lane, heading along it, at the
/// scenario's target speed; it stops dead (and starts again at once) when its body stretched
/// kEgoStopGapM forward would touch an agent. No lights, no route: enough to drive the
/// scripted agents, which are what these tests are about.
class ScriptedEgo {
 public:
  ScriptedEgo(const Scenario& scenario, const world::World& world)
      : path_(world::LaneTravelPath(*world.FindRoad(scenario.ego.start.lane.road), scenario.ego.start.lane.lane)),
        s_(scenario.ego.start.s_m),
        target_speed_(scenario.ego.target_speed_mps),
        state_(ScenarioRunner::InitialEgoState(scenario, world, params_)) {}

  /// The state dt later, given where the agents are now.
  const vehicle::VehicleState& Step(double dt, const std::vector<AgentState>& agents) {
    const double next_s = std::min(s_ + target_speed_ * dt, path_.Length());
    vehicle::Footprint probe = vehicle::FootprintOf(At(next_s, target_speed_, state_.t + dt), params_);
    probe.center += kEgoStopGapM / 2 * probe.AxisX();
    probe.half_length += kEgoStopGapM / 2;
    const bool blocked = std::any_of(agents.begin(), agents.end(),
                                     [&](const AgentState& agent) { return vehicle::Overlaps(probe, agent.footprint); });
    if (!blocked) s_ = next_s;
    state_ = At(s_, blocked || s_ >= path_.Length() ? 0.0 : target_speed_, state_.t + dt);
    return state_;
  }

  const vehicle::VehicleState& state() const { return state_; }
  const world::LanePath& path() const { return path_; }
  const vehicle::VehicleParams& params() const { return params_; }
  /// Arc length of the front bumper along the lane.
  double front_s() const { return s_ + params_.footprint_center_offset_m + params_.length_m / 2; }

 private:
  vehicle::VehicleState At(double s, double speed, double t) const {
    vehicle::VehicleState state;
    const Eigen::Vector2d p = path_.PointAt(s);
    state.x = p.x();
    state.y = p.y();
    state.yaw = path_.HeadingAt(s);
    state.speed = speed;
    state.t = t;
    return state;
  }

  vehicle::VehicleParams params_;
  world::LanePath path_;
  double s_;
  double target_speed_;
  vehicle::VehicleState state_;
};

/// One step of a run: the time, the ego's front along its lane, and the agents, after the step.
struct Sample {
  double t = 0;
  double ego_front_s = 0;
  double ego_speed = 0;
  std::vector<AgentState> agents;
};

struct RunResult {
  Scenario scenario;
  std::vector<Sample> samples;
  std::vector<std::string> fired;
  std::vector<Collision> collisions;
  /// When each event ("agent/event") fired, s.
  std::map<std::string, double> fired_at;
};

/// Runs `file` loaded against `world` to its end with the scripted ego.
RunResult RunShipped(const std::string& file, const world::World& world) {
  RunResult run;
  run.scenario = LoadScenario(file, world);
  ScriptedEgo ego(run.scenario, world);
  ScenarioRunner runner(run.scenario, world, ego.params(), kFirstAgent);
  while (!runner.finished()) {
    const std::size_t fired_before = runner.fired_events().size();
    runner.Step(kDt, ego.Step(kDt, runner.agents()));
    for (std::size_t i = fired_before; i < runner.fired_events().size(); ++i) {
      run.fired_at[runner.fired_events()[i]] = runner.time_s();
    }
    run.samples.push_back({runner.time_s(), ego.front_s(), ego.state().speed, runner.agents()});
  }
  run.fired = runner.fired_events();
  run.collisions = runner.collisions();
  return run;
}

const AgentState& AgentIn(const Sample& sample, const std::string& id) {
  return *std::find_if(sample.agents.begin(), sample.agents.end(), [&](const AgentState& a) { return a.id == id; });
}

std::string Describe(const std::vector<Collision>& collisions) {
  std::string text;
  for (const Collision& c : collisions) text += c.first + " hit " + c.other + " at " + std::to_string(c.time_s) + " s; ";
  return text;
}

struct WorldCase {
  const char* name;
  const world::World& (*pick)(const Worlds&);
};
const WorldCase kWorldCases[] = {{"twin", [](const Worlds& w) -> const world::World& { return w.twin; }},
                                 {"physical", [](const Worlds& w) -> const world::World& { return w.physical; }}};

// --- loading ------------------------------------------------------------------------------

TEST(ShippedScenarios, NameMocamCityAndLoadAgainstTwinAndPhysicalWorld) {
  for (const char* file : {"car_following.yaml", "cut_in.yaml", "red_light.yaml"}) {
    const std::string path = ShippedScenario(file);
    const auto [world_path, physical_path] = ScenarioWorldPaths(path);
    EXPECT_THAT(world_path, EndsWith("deploy/worlds/mocam_city.yaml")) << file;
    EXPECT_THAT(physical_path, EndsWith("deploy/worlds/mocam_city.physical.yaml")) << file;
    const Worlds& worlds = WorldsOf(path);
    EXPECT_EQ(worlds.twin.name, "mocam_city");
    for (const WorldCase& c : kWorldCases) {
      const Scenario scenario = LoadScenario(path, c.pick(worlds));
      EXPECT_EQ(scenario.name + ".yaml", file) << c.name;
      EXPECT_GE(scenario.duration_s, 20) << file;
      EXPECT_LE(scenario.duration_s, 40) << file;
      EXPECT_EQ(scenario.ego.start.lane.road, "main_ew") << file;
      EXPECT_EQ(scenario.ego.start.lane.lane, 0) << file;  // eastbound, the right-hand lane
      EXPECT_NEAR(scenario.ego.target_speed_mps, 0.5, 0.1) << file;
      for (const AgentSpec& agent : scenario.agents) {
        EXPECT_LE(agent.speed_mps, 1.0) << file << " " << agent.id;  // a LIMO's top speed
        for (const Event& event : agent.events) {
          if (event.action.kind == Action::Kind::kSetSpeed) {
            EXPECT_LE(event.action.speed_mps, 1.0) << event.id;
          }
        }
      }
    }
  }
}

TEST(ShippedScenarios, EveryFileLoadsAgainstItsTwinAndPhysicalWorldWithARoute) {
  // The paper's three scenarios exist on both worlds (agx_*.yaml on agx_indoor), plus turns.yaml.
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(SVR_SOURCE_DIR) + "/deploy/scenarios")) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_THAT(names, ::testing::IsSupersetOf({"agx_car_following.yaml", "agx_cut_in.yaml", "agx_red_light.yaml",
                                              "car_following.yaml", "cut_in.yaml", "red_light.yaml", "turns.yaml"}));
  for (const std::string& name : names) {
    const std::string path = ShippedScenario(name);
    const Worlds& worlds = WorldsOf(path);
    for (const WorldCase& c : kWorldCases) {
      const Scenario scenario = LoadScenario(path, c.pick(worlds));
      EXPECT_EQ(scenario.name + ".yaml", name) << c.name;
      EXPECT_FALSE(scenario.ego.route.empty()) << name;
      EXPECT_NEAR(scenario.ego.target_speed_mps, 0.5, 0.1) << name;
    }
  }
}

// --- the stories ----------------------------------------------------------------------------

TEST(ShippedScenarios, CarFollowingLeadWaitsAtARedLightThenGoesOnGreen) {
  const std::string path = ShippedScenario("car_following.yaml");
  for (const WorldCase& c : kWorldCases) {
    SCOPED_TRACE(c.name);
    const world::World& world = c.pick(WorldsOf(path));
    const RunResult run = RunShipped(path, world);
    ASSERT_EQ(run.scenario.agents.size(), 1U);
    const AgentSpec& lead_spec = run.scenario.agents[0];
    ASSERT_TRUE(lead_spec.start.has_value());
    EXPECT_TRUE(lead_spec.obeys_lights);
    EXPECT_EQ(lead_spec.start->lane.road, run.scenario.ego.start.lane.road);
    EXPECT_EQ(lead_spec.start->lane.lane, run.scenario.ego.start.lane.lane);
    const world::LanePath lane = world::LaneTravelPath(*world.FindRoad(lead_spec.start->lane.road), lead_spec.start->lane.lane);
    const std::vector<LightStop> stops = LightStopsOn(world, lead_spec.start->lane);
    ASSERT_FALSE(stops.empty());

    // Per stop line: how long the lead stood still just before it while its light was not
    // green, and when (and on which light) it crossed it afterwards.
    std::vector<double> waited_s(stops.size(), 0.0);
    std::vector<double> crossed_at(stops.size(), -1.0);
    std::vector<world::LightState> crossed_on(stops.size(), world::LightState::kRed);
    double ego_waited_s = 0;
    double previous_front = -1;
    for (const Sample& sample : run.samples) {
      const AgentState& lead = AgentIn(sample, lead_spec.id);
      const double front = lane.Project(lead.footprint.center).s_m + lead.size.x() / 2;
      for (std::size_t k = 0; k < stops.size(); ++k) {
        const world::LightState state = stops[k].light->StateAt(sample.t);
        const double gap = stops[k].s_m - front;
        if (lead.speed_mps == 0 && gap >= 0 && gap <= kAtStopLineM && state != world::LightState::kGreen) {
          waited_s[k] += kDt;
          if (sample.ego_speed == 0) ego_waited_s += kDt;
        }
        if (previous_front >= 0 && previous_front < stops[k].s_m && front >= stops[k].s_m) {
          crossed_at[k] = sample.t;
          crossed_on[k] = state;
        }
      }
      previous_front = front;
      // The ego follows: it never reaches the lead's rear bumper.
      EXPECT_LT(sample.ego_front_s, front - lead.size.x()) << "at " << sample.t << " s";
    }
    bool met_a_red = false;
    for (std::size_t k = 0; k < stops.size(); ++k) {
      if (waited_s[k] < 3.0) continue;
      met_a_red = true;
      EXPECT_GT(crossed_at[k], 0) << "the lead never passed " << stops[k].stop_line->id;
      EXPECT_EQ(crossed_on[k], world::LightState::kGreen) << stops[k].stop_line->id;
    }
    EXPECT_TRUE(met_a_red) << "the lead never waited 3 s at a red light";
    EXPECT_GT(ego_waited_s, 1.0) << "the ego never stood behind the waiting lead";
    EXPECT_TRUE(run.collisions.empty()) << Describe(run.collisions);
  }
}

TEST(ShippedScenarios, CutInOvertakesChangesIntoTheEgosLaneThenBrakes) {
  const std::string path = ShippedScenario("cut_in.yaml");
  for (const WorldCase& c : kWorldCases) {
    SCOPED_TRACE(c.name);
    const world::World& world = c.pick(WorldsOf(path));
    const RunResult run = RunShipped(path, world);
    const world::LanePath ego_lane =
        world::LaneTravelPath(*world.FindRoad(run.scenario.ego.start.lane.road), run.scenario.ego.start.lane.lane);
    ASSERT_EQ(run.scenario.agents.size(), 1U);
    const AgentSpec& cutter = run.scenario.agents[0];
    ASSERT_TRUE(cutter.start.has_value());
    EXPECT_EQ(cutter.start->lane.road, run.scenario.ego.start.lane.road);
    EXPECT_NE(cutter.start->lane.lane, run.scenario.ego.start.lane.lane);
    // Every event fired, in the order of the file: speed up, cut in, brake (, drive on).
    std::vector<std::string> expected;
    for (const Event& event : cutter.events) expected.push_back(cutter.id + "/" + event.id);
    EXPECT_THAT(run.fired, ElementsAreArray(expected));
    ASSERT_GE(cutter.events.size(), 3U);
    EXPECT_EQ(cutter.events[0].action.kind, Action::Kind::kSetSpeed);
    EXPECT_EQ(cutter.events[1].when.kind, Trigger::Kind::kAheadOfEgo);
    EXPECT_EQ(cutter.events[1].action.kind, Action::Kind::kChangeLane);
    EXPECT_EQ(cutter.events[1].action.lane, run.scenario.ego.start.lane.lane);
    EXPECT_EQ(cutter.events[2].when.kind, Trigger::Kind::kAfterEvent);
    EXPECT_EQ(cutter.events[2].action.kind, Action::Kind::kStop);
    EXPECT_GE(cutter.events[2].action.accel_mps2, 2.0) << "not a hard brake";

    // When it brakes it is already in the ego's lane, ahead of the ego.
    const double brake_t = run.fired_at.at(cutter.id + "/" + cutter.events[2].id);
    const Sample& at_brake = *std::find_if(run.samples.begin(), run.samples.end(),
                                           [&](const Sample& s) { return s.t >= brake_t; });
    const AgentState& braking = AgentIn(at_brake, cutter.id);
    EXPECT_NEAR(ego_lane.Project(braking.footprint.center).lateral_m, 0, kOnLaneToleranceM);
    EXPECT_GT(ego_lane.Project(braking.footprint.center).s_m - braking.size.x() / 2, at_brake.ego_front_s);
    // It ends in the ego's lane, ahead of the ego.
    const AgentState& last = AgentIn(run.samples.back(), cutter.id);
    const world::PathProjection on_ego_lane = ego_lane.Project(last.footprint.center);
    EXPECT_NEAR(on_ego_lane.lateral_m, 0, kOnLaneToleranceM);
    EXPECT_GT(on_ego_lane.s_m - last.size.x() / 2, run.samples.back().ego_front_s);
    EXPECT_TRUE(run.collisions.empty()) << Describe(run.collisions);
  }
}

TEST(ShippedScenarios, RedLightRunnerCrossesInFrontOfTheEgoWhileTheEgoHasGreen) {
  const std::string path = ShippedScenario("red_light.yaml");
  for (const WorldCase& c : kWorldCases) {
    SCOPED_TRACE(c.name);
    const world::World& world = c.pick(WorldsOf(path));
    const RunResult run = RunShipped(path, world);
    const world::LanePath ego_lane =
        world::LaneTravelPath(*world.FindRoad(run.scenario.ego.start.lane.road), run.scenario.ego.start.lane.lane);
    ASSERT_EQ(run.scenario.agents.size(), 1U);
    const AgentSpec& runner_spec = run.scenario.agents[0];
    ASSERT_TRUE(runner_spec.start.has_value());
    EXPECT_FALSE(runner_spec.obeys_lights);

    // The intersection it drives through, and the stop lines of its lane and the ego's there.
    const world::Intersection* crossed = nullptr;
    for (const Sample& sample : run.samples) {
      for (const world::Intersection& intersection : world.intersections) {
        if (OutsideSquare(intersection, AgentIn(sample, runner_spec.id).footprint.center) < 0) crossed = &intersection;
      }
      if (crossed != nullptr) break;
    }
    ASSERT_NE(crossed, nullptr) << "the agent never entered an intersection";
    const auto nearest_stop = [&](const world::LaneRef& lane) {
      const std::vector<LightStop> stops = LightStopsOn(world, lane);
      const world::LanePath path = world::LaneTravelPath(*world.FindRoad(lane.road), lane.lane);
      return *std::min_element(stops.begin(), stops.end(), [&](const LightStop& a, const LightStop& b) {
        return (path.PointAt(a.s_m) - crossed->center).norm() < (path.PointAt(b.s_m) - crossed->center).norm();
      });
    };
    const LightStop ego_stop = nearest_stop(run.scenario.ego.start.lane);
    const LightStop agent_stop = nearest_stop(runner_spec.start->lane);
    EXPECT_NE(ego_stop.stop_line->road, agent_stop.stop_line->road) << "not crossing paths";
    const world::LanePath agent_lane =
        world::LaneTravelPath(*world.FindRoad(runner_spec.start->lane.road), runner_spec.start->lane.lane);

    int steps_inside = 0;
    double previous_lateral = std::nan("");
    double previous_front = -1;
    bool crossed_ego_lane = false;
    for (const Sample& sample : run.samples) {
      const AgentState& agent = AgentIn(sample, runner_spec.id);
      if (OutsideSquare(*crossed, agent.footprint.center) < 0) {
        ++steps_inside;
        EXPECT_EQ(ego_stop.light->StateAt(sample.t), world::LightState::kGreen)
            << "the agent is in " << crossed->id << " at " << sample.t << " s but " << ego_stop.light->id << " is not green";
      }
      // It runs its own red light.
      const double front = agent_lane.Project(agent.footprint.center).s_m + agent.size.x() / 2;
      if (previous_front >= 0 && previous_front < agent_stop.s_m && front >= agent_stop.s_m) {
        EXPECT_EQ(agent_stop.light->StateAt(sample.t), world::LightState::kRed) << agent_stop.light->id;
      }
      previous_front = front;
      // It crosses the ego's lane ahead of the ego's front bumper, and close to it (a real
      // conflict: within 1.5 m).
      const world::PathProjection on_ego_lane = ego_lane.Project(agent.footprint.center);
      if (!std::isnan(previous_lateral) && (previous_lateral < 0) != (on_ego_lane.lateral_m < 0)) {
        crossed_ego_lane = true;
        EXPECT_GT(on_ego_lane.s_m - agent.size.y() / 2, sample.ego_front_s) << "crossed behind the ego's front";
        EXPECT_LT(on_ego_lane.s_m - sample.ego_front_s, 1.5) << "crossed far ahead of the ego";
      }
      previous_lateral = on_ego_lane.lateral_m;
    }
    EXPECT_GT(steps_inside, 0);
    EXPECT_TRUE(crossed_ego_lane) << "the agent never crossed the ego's lane";
    EXPECT_TRUE(run.collisions.empty()) << Describe(run.collisions);
  }
}

}  // namespace
}  // namespace svr::scenario
