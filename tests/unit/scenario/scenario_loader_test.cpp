#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scenario_test_world.h"
#include "svr/base/config.h"
#include "svr/scenario/scenario.h"

namespace svr::scenario {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const world::World& World() {
  static const world::World kWorld = testing::TestWorld();
  return kWorld;
}

constexpr const char* kValid = R"(
name: cut_in_test
world: test_strip.yaml
physical: test_strip.physical.yaml
duration_s: 12
ego:
  start: {road: avenue, lane: 0, s_m: 1.0}
  target_speed_mps: 0.5
agents:
  - id: cutter
    start: {road: avenue, lane: 1, s_m: 0.2}
    speed_mps: 0.5
    events:
      - id: pass
        when: {time_s: 1.0}
        do: {set_speed_mps: 0.9, accel_mps2: 0.5}
      - id: cut
        when: {ahead_of_ego_m: 0.6}
        do: {change_lane: 0, duration_s: 1.0}
      - id: brake
        when: {after_event: {id: cut, delay_s: 0.5}}
        do: {stop: true, accel_mps2: 2.0}
  - id: walker
    kind: pedestrian
    waypoints: [{xy: [8, -2]}, {xy: [8, 2]}]
    speed_mps: 0.3
)";

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadScenarioFromString(yaml, "scenarios/bad.yaml", World());
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "(no error)";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(LoadScenario, ReadsEgoAgentsAndEventsAndResolvesPaths) {
  const Scenario scenario = LoadScenarioFromString(kValid, "deploy/scenarios/cut_in_test.yaml", World());
  EXPECT_EQ(scenario.name, "cut_in_test");
  EXPECT_EQ(scenario.world_path, "deploy/scenarios/test_strip.yaml");
  EXPECT_EQ(scenario.physical_path, "deploy/scenarios/test_strip.physical.yaml");
  EXPECT_DOUBLE_EQ(scenario.duration_s, 12);
  EXPECT_EQ(scenario.ego.start.lane.road, "avenue");
  EXPECT_DOUBLE_EQ(scenario.ego.start.s_m, 1.0);
  ASSERT_EQ(scenario.ego.route.size(), 1U);  // the start lane is always the first of the route
  ASSERT_EQ(scenario.agents.size(), 2U);
  const AgentSpec& cutter = scenario.agents[0];
  ASSERT_EQ(cutter.events.size(), 3U);
  EXPECT_EQ(cutter.events[1].when.kind, Trigger::Kind::kAheadOfEgo);
  EXPECT_EQ(cutter.events[1].action.kind, Action::Kind::kChangeLane);
  EXPECT_EQ(cutter.events[2].when.kind, Trigger::Kind::kAfterEvent);
  EXPECT_EQ(cutter.events[2].when.event, "cut");
  EXPECT_DOUBLE_EQ(cutter.events[2].when.value, 0.5);
  EXPECT_EQ(cutter.events[2].action.kind, Action::Kind::kStop);
  EXPECT_EQ(scenario.agents[1].kind, AgentSpec::Kind::kPedestrian);
  EXPECT_EQ(scenario.agents[1].waypoints.size(), 2U);
}

TEST(LoadScenario, RejectsALaneOfAMissingRoadNamingFileKeyAndReason) {
  const std::string message = ErrorOf(Replace(kValid, "start: {road: avenue, lane: 0, s_m: 1.0}",
                                              "start: {road: boulevard, lane: 0, s_m: 1.0}"));
  EXPECT_THAT(message, AllOf(HasSubstr("scenarios/bad.yaml"), HasSubstr("ego.start.road"),
                             HasSubstr("no road with id 'boulevard'")));
}

TEST(LoadScenario, RejectsUnknownKeysMissingFieldsAndBadReferences) {
  EXPECT_THAT(ErrorOf(Replace(kValid, "duration_s: 12", "duration_s: 12\nspeeed: 3")), HasSubstr("unknown key 'speeed'"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "name: cut_in_test\n", "")), HasSubstr("missing required key 'name'"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "lane: 1, s_m: 0.2", "lane: 7, s_m: 0.2")),
              AllOf(HasSubstr("agents[0].start.lane"), HasSubstr("out of range")));
  EXPECT_THAT(ErrorOf(Replace(kValid, "s_m: 0.2", "s_m: 99")), AllOf(HasSubstr("agents[0].start.s_m"), HasSubstr("must be in [0, 20")));
  // A NaN passed every comparison and failed later with messages that never named it.
  EXPECT_THAT(ErrorOf(Replace(kValid, "s_m: 0.2", "s_m: .nan")), AllOf(HasSubstr("agents[0].start.s_m"), HasSubstr("must be in [0, 20")));
  EXPECT_THAT(ErrorOf(Replace(kValid, "s_m: 1.0}", "s_m: .nan}")), HasSubstr("ego.start.s_m"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "speed_mps: 0.5\n    events", "speed_mps: 0.5\n    size: [0.4, 1e30, 0.2]\n    events")),
              AllOf(HasSubstr("agents[0].size"), HasSubstr("each in (0, 1000]")));
  EXPECT_THAT(ErrorOf(Replace(kValid, "{change_lane: 0,", "{change_lane: 2,")),
              HasSubstr("not a lane in the agent's direction of travel"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "{id: cut, delay_s: 0.5}", "{id: cutt, delay_s: 0.5}")),
              HasSubstr("no earlier event 'cutt'"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "when: {time_s: 1.0}", "when: {time_s: 1.0, ttc_below_s: 2}")),
              HasSubstr("needs exactly one of time_s"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "speed_mps: 0.3", "speed_mps: -0.3")),
              AllOf(HasSubstr("agents[1].speed_mps"), HasSubstr("expected a value in [0, 20]")));
  EXPECT_THAT(ErrorOf(Replace(kValid, "when: {time_s: 1.0}", "when: {light: {id: light_nb, state: red}}")),
              HasSubstr("no traffic light 'light_nb'"));
}

TEST(LoadScenario, LiveryIsReadByNameOrIndexElseChosenFromTheAgentId) {
  const Scenario defaults = LoadScenarioFromString(kValid, "s.yaml", World());
  EXPECT_EQ(defaults.agents[0].livery, world::DefaultLivery(world::AgentKind::kVehicle, "cutter"));
  EXPECT_EQ(defaults.agents[1].livery, world::DefaultLivery(world::AgentKind::kPedestrian, "walker"));
  EXPECT_TRUE(defaults.agents[0].livery_paints_body);  // no material named

  const std::string named = Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    livery: taxi\n");
  const Scenario by_name = LoadScenarioFromString(Replace(named, "kind: pedestrian", "kind: pedestrian\n    livery: 2"),
                                                  "s.yaml", World());
  EXPECT_EQ(by_name.agents[0].livery, *world::FindLivery(world::AgentKind::kVehicle, "taxi"));
  EXPECT_EQ(by_name.agents[1].livery, 2);
}

TEST(LoadScenario, ANamedMaterialKeepsItsColourTheLiveryPaintsTheBodyOtherwise) {
  const world::Livery& taxi = world::Liveries(world::AgentKind::kVehicle)[*world::FindLivery(world::AgentKind::kVehicle, "taxi")];
  const std::string taxi_yaml = Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    livery: taxi\n");
  const Scenario painted = LoadScenarioFromString(taxi_yaml, "s.yaml", World());
  const world::AgentAppearance livery_body = AppearanceOf(painted.agents[0], World());
  EXPECT_EQ(livery_body.body.name, "agent_vehicle");
  EXPECT_EQ(livery_body.body.base_color, taxi.body);
  EXPECT_EQ(livery_body.livery, *world::FindLivery(world::AgentKind::kVehicle, "taxi"));
  EXPECT_EQ(livery_body.size, painted.agents[0].size);

  const Scenario named = LoadScenarioFromString(Replace(taxi_yaml, "livery: taxi\n", "livery: taxi\n    material: agent_vehicle\n"),
                                                "s.yaml", World());
  EXPECT_FALSE(named.agents[0].livery_paints_body);
  EXPECT_EQ(AppearanceOf(named.agents[0], World()).body.base_color, World().MaterialNamed("agent_vehicle").base_color);
}

TEST(LoadScenario, RejectsAnUnknownLiveryNamingTheAgentAndTheLiveriesOfItsKind) {
  EXPECT_THAT(ErrorOf(Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    livery: pink\n")),
              AllOf(HasSubstr("agents[0].livery"), HasSubstr("agent 'cutter': no vehicle livery 'pink'; vehicle liveries: red, white,")));
  // A pedestrian has no car paint.
  EXPECT_THAT(ErrorOf(Replace(kValid, "kind: pedestrian", "kind: pedestrian\n    livery: taxi")),
              AllOf(HasSubstr("agents[1].livery"), HasSubstr("agent 'walker': no pedestrian livery 'taxi'; pedestrian liveries: hi_vis,")));
  EXPECT_THAT(ErrorOf(Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    livery: 7\n")),
              HasSubstr("agent 'cutter': livery 7 is out of range [0, 6]; vehicle liveries: red,"));
  EXPECT_THAT(ErrorOf(Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    livery: 123456789012\n")),
              HasSubstr("agent 'cutter': livery 123456789012 is out of range [0, 6]"));
}

TEST(AppearanceOf, RejectsALiveryOutOfRangeNamingTheAgent) {
  AgentSpec agent;
  agent.id = "lead";
  agent.livery = 99;
  try {
    (void)AppearanceOf(agent, World());
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("AppearanceOf: agent 'lead': livery 99 is out of range [0, 6]"));
  }
}

TEST(LoadScenario, AgentsAreVirtualUnlessMarkedPhysical) {
  const Scenario defaults = LoadScenarioFromString(kValid, "s.yaml", World());
  EXPECT_FALSE(defaults.agents[0].physical);
  EXPECT_FALSE(defaults.agents[1].physical);
  EXPECT_FALSE(HasPhysicalAgents(defaults));

  const Scenario marked =
      LoadScenarioFromString(Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    physical: true\n"), "s.yaml", World());
  EXPECT_TRUE(marked.agents[0].physical);
  EXPECT_FALSE(marked.agents[1].physical);
  EXPECT_TRUE(HasPhysicalAgents(marked));
}

TEST(LoadScenario, RejectsAPhysicalFlagThatIsNotABoolean) {
  EXPECT_THAT(ErrorOf(Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    physical: yes_please\n")),
              AllOf(HasSubstr("scenarios/bad.yaml"), HasSubstr("agents[0].physical"), HasSubstr("true or false"),
                    HasSubstr("yes_please")));
}

TEST(MakeAgentsPhysical, MarksEveryAgentAndTheyWearThePhysicalBody) {
  Scenario scenario = LoadScenarioFromString(kValid, "s.yaml", World());
  const world::AgentAppearance virtual_look = AppearanceOf(scenario.agents[0], World());
  MakeAgentsPhysical(scenario);
  ASSERT_TRUE(scenario.agents[0].physical && scenario.agents[1].physical);
  const world::AgentAppearance car = AppearanceOf(scenario.agents[0], World());
  const world::AgentAppearance walker = AppearanceOf(scenario.agents[1], World());
  EXPECT_EQ(car.body.name, "physical_vehicle");
  EXPECT_EQ(walker.body.name, "physical_pedestrian");
  EXPECT_EQ(car.size, virtual_look.size);
  EXPECT_EQ(car.livery, virtual_look.livery);  // the trim keeps its livery colour
  // No livery body colour of the virtual agents is the physical body's, and none has a pattern.
  for (const world::Livery& livery : world::Liveries(world::AgentKind::kVehicle)) {
    EXPECT_GT((livery.body - car.body.base_color).norm(), 0.2F) << livery.name;
  }
  EXPECT_NE(car.body.pattern, world::Pattern::kSolid);
  EXPECT_NE(virtual_look.body.name, car.body.name);
}

TEST(AppearanceOf, APhysicalAgentThatNamesAMaterialKeepsIt) {
  const std::string yaml =
      Replace(kValid, "  - id: cutter\n", "  - id: cutter\n    physical: true\n    material: agent_vehicle\n");
  const Scenario scenario = LoadScenarioFromString(yaml, "s.yaml", World());
  EXPECT_EQ(AppearanceOf(scenario.agents[0], World()).body.name, "agent_vehicle");
}

}  // namespace
}  // namespace svr::scenario
