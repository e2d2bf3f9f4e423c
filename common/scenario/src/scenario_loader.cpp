#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>

#include "svr/base/config.h"
#include "svr/scenario/scenario.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace svr::scenario {
namespace {

std::string ResolveRelativeTo(const std::string& origin, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(origin).parent_path() / path).lexically_normal().string();
}

LanePosition ReadLanePosition(const ConfigNode& node, const world::World& world) {
  LanePosition position;
  position.lane = world::ReadLaneRef(node, world);
  position.s_m = node.Get<double>("s_m", 0.0);
  const world::Road& road = *world.FindRoad(position.lane.road);
  const double length = world::LaneTravelPath(road, position.lane.lane).Length();
  // Written so that a NaN fails; a closed lane takes one lap at most.
  if (!(position.s_m >= 0 && position.s_m <= length)) {
    throw node.Error("s_m", "must be in [0, " + std::to_string(length) + "] (the length of lane " +
                                std::to_string(position.lane.lane) + " of road '" + road.id + "')");
  }
  return position;
}

world::LightState ReadLightState(const ConfigNode& node, const std::string& key) {
  const std::string text = node.Get<std::string>(key);
  if (text == "red") return world::LightState::kRed;
  if (text == "yellow") return world::LightState::kYellow;
  if (text == "green") return world::LightState::kGreen;
  throw node.Error(key, "expected red, yellow or green, got '" + text + "'");
}

Trigger ReadTrigger(const ConfigNode& node, const world::World& world, const std::set<std::string>& events) {
  Trigger trigger;
  int conditions = 0;
  auto number = [&](const char* key, Trigger::Kind kind, double lo, double hi) {
    if (!node.Has(key)) return;
    ++conditions;
    trigger.kind = kind;
    trigger.value = node.GetInRange<double>(key, lo, hi);
  };
  number("time_s", Trigger::Kind::kTime, 0, 1e6);
  number("ego_distance_below_m", Trigger::Kind::kEgoDistanceBelow, 0, 1e3);
  number("ttc_below_s", Trigger::Kind::kTimeToCollisionBelow, 0, 1e3);
  number("ahead_of_ego_m", Trigger::Kind::kAheadOfEgo, -1e3, 1e3);
  if (auto light = node.OptionalChild("light")) {
    ++conditions;
    trigger.kind = Trigger::Kind::kLightState;
    trigger.light = light->Get<std::string>("id");
    trigger.state = ReadLightState(*light, "state");
    bool known = false;
    for (const auto& l : world.traffic_lights) known = known || l.id == trigger.light;
    if (!known) throw light->Error("id", "no traffic light '" + trigger.light + "' in world '" + world.name + "'");
  }
  if (auto after = node.OptionalChild("after_event")) {
    ++conditions;
    trigger.kind = Trigger::Kind::kAfterEvent;
    trigger.event = after->Get<std::string>("id");
    trigger.value = after->GetInRange<double>("delay_s", 0, 1e6, 0.0);
    if (events.count(trigger.event) == 0) {
      throw after->Error("id", "no earlier event '" + trigger.event + "' of this agent");
    }
  }
  if (conditions != 1) {
    throw node.Error("", "needs exactly one of time_s, ego_distance_below_m, ttc_below_s, ahead_of_ego_m, light, "
                         "after_event (found " + std::to_string(conditions) + ")");
  }
  return trigger;
}

Action ReadAction(const ConfigNode& node, const AgentSpec& agent, const world::World& world) {
  Action action;
  int actions = 0;
  if (node.Has("set_speed_mps")) {
    ++actions;
    action.kind = Action::Kind::kSetSpeed;
    action.speed_mps = node.GetInRange<double>("set_speed_mps", 0, 20);
  }
  if (node.Has("change_lane")) {
    ++actions;
    action.kind = Action::Kind::kChangeLane;
    action.lane = node.Get<int>("change_lane");
    if (!agent.start) throw node.Error("change_lane", "only lane-following agents can change lanes");
    const world::Road& road = *world.FindRoad(agent.start->lane.road);
    if (action.lane < 0 || action.lane >= road.lanes ||
        world::LaneRunsAgainstCenterline(road, action.lane) != world::LaneRunsAgainstCenterline(road, agent.start->lane.lane)) {
      throw node.Error("change_lane", "lane " + std::to_string(action.lane) + " of road '" + road.id +
                                          "' is not a lane in the agent's direction of travel");
    }
  }
  if (node.Has("stop")) {
    ++actions;
    action.kind = Action::Kind::kStop;
    if (!node.Get<bool>("stop")) throw node.Error("stop", "write `stop: true`, or leave the action out");
  }
  if (actions != 1) {
    throw node.Error("", "needs exactly one of set_speed_mps, change_lane, stop (found " + std::to_string(actions) + ")");
  }
  action.accel_mps2 = node.GetInRange<double>("accel_mps2", 0.01, 20, action.accel_mps2);
  action.duration_s = node.GetInRange<double>("duration_s", 0.05, 60, action.duration_s);
  return action;
}

// `livery` is an index into world::Liveries(kind) or a livery's name.
int ReadLivery(const ConfigNode& node, const AgentSpec& agent) {
  const std::string text = node.Get<std::string>("livery");
  const std::string kind = world::ToString(agent.kind);
  const std::string known = kind + " liveries: " + world::LiveryNames(agent.kind);
  const auto count = static_cast<int>(world::Liveries(agent.kind).size());
  if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
    const int index = text.size() <= 4 ? std::stoi(text) : count;
    if (index >= count) {
      throw node.Error("livery", "agent '" + agent.id + "': livery " + text + " is out of range [0, " +
                                     std::to_string(count - 1) + "]; " + known);
    }
    return index;
  }
  const std::optional<int> index = world::FindLivery(agent.kind, text);
  if (!index) throw node.Error("livery", "agent '" + agent.id + "': no " + kind + " livery '" + text + "'; " + known);
  return *index;
}

AgentSpec ReadAgent(const ConfigNode& node, const world::World& world) {
  AgentSpec agent;
  agent.id = node.Get<std::string>("id");
  const std::string kind = node.Get<std::string>("kind", std::string("vehicle"));
  if (kind == "vehicle") {
    agent.kind = AgentSpec::Kind::kVehicle;
  } else if (kind == "pedestrian") {
    agent.kind = AgentSpec::Kind::kPedestrian;
    agent.size = {0.08, 0.08, 0.22};
    agent.material = "agent_pedestrian";
  } else {
    throw node.Error("kind", "expected vehicle or pedestrian, got '" + kind + "'");
  }
  if (node.Has("size")) {
    const std::vector<double> size = node.Get<std::vector<double>>("size");
    if (size.size() != 3 || !std::all_of(size.begin(), size.end(), [](double v) { return v > 0 && v <= 1e3; })) {
      throw node.Error("size", "expected [length, width, height] in metres, each in (0, 1000]");
    }
    agent.size = {size[0], size[1], size[2]};
  }
  agent.livery_paints_body = !node.Has("material");
  agent.material = node.Get<std::string>("material", agent.material);
  if (world.materials.count(agent.material) == 0) {
    throw node.Error("material", "no material '" + agent.material + "' in world '" + world.name + "'");
  }
  agent.livery = node.Has("livery") ? ReadLivery(node, agent) : world::DefaultLivery(agent.kind, agent.id);
  if (auto start = node.OptionalChild("start")) agent.start = ReadLanePosition(*start, world);
  if (node.Has("waypoints")) {
    for (const ConfigNode& point : node.ChildList("waypoints")) {
      const std::vector<double> xy = point.Get<std::vector<double>>("xy");
      if (xy.size() != 2 || !std::all_of(xy.begin(), xy.end(), [](double v) { return std::abs(v) <= 1e6; })) {
        throw point.Error("xy", "expected [x, y] in metres, each finite and within +-1e6");
      }
      agent.waypoints.emplace_back(xy[0], xy[1]);
    }
    if (agent.waypoints.size() < 2) throw node.Error("waypoints", "needs at least 2 points");
  }
  if (agent.start.has_value() == !agent.waypoints.empty()) {
    throw node.Error("", "needs exactly one of start (follow a lane) or waypoints");
  }
  agent.loop = node.Get<bool>("loop", false);
  agent.speed_mps = node.GetInRange<double>("speed_mps", 0, 20, 0.0);
  agent.obeys_lights = node.Get<bool>("obeys_lights", false);
  if (agent.obeys_lights && !agent.start) throw node.Error("obeys_lights", "only lane-following agents obey lights");
  agent.physical = node.Get<bool>("physical", false);
  std::set<std::string> event_ids;
  if (node.Has("events")) {
    for (const ConfigNode& event_node : node.ChildList("events")) {
      Event event;
      event.id = event_node.Get<std::string>("id", "event" + std::to_string(agent.events.size()));
      event.when = ReadTrigger(event_node.Child("when"), world, event_ids);
      event.action = ReadAction(event_node.Child("do"), agent, world);
      if (!event_ids.insert(event.id).second) throw event_node.Error("id", "duplicate event id '" + event.id + "'");
      agent.events.push_back(event);
    }
  }
  return agent;
}

Scenario ReadScenario(const ConfigNode& root, const std::string& origin, const world::World& world) {
  Scenario scenario;
  scenario.source_path = origin;
  scenario.name = root.Get<std::string>("name");
  scenario.world_path = ResolveRelativeTo(origin, root.Get<std::string>("world"));
  scenario.physical_path = ResolveRelativeTo(origin, root.Get<std::string>("physical", std::string()));
  scenario.duration_s = root.GetInRange<double>("duration_s", 0.1, 1e5, scenario.duration_s);
  scenario.seed = root.Get<std::uint64_t>("seed", scenario.seed);

  const ConfigNode ego = root.Child("ego");
  scenario.ego.start = ReadLanePosition(ego.Child("start"), world);
  scenario.ego.speed_mps = ego.GetInRange<double>("speed_mps", 0, 20, 0.0);
  scenario.ego.target_speed_mps = ego.GetInRange<double>("target_speed_mps", 0.01, 20, scenario.ego.target_speed_mps);
  if (ego.Has("route")) {
    for (const ConfigNode& lane : ego.ChildList("route")) scenario.ego.route.push_back(world::ReadLaneRef(lane, world));
  }
  if (scenario.ego.route.empty() || scenario.ego.route.front().road != scenario.ego.start.lane.road ||
      scenario.ego.route.front().lane != scenario.ego.start.lane.lane) {
    scenario.ego.route.insert(scenario.ego.route.begin(), scenario.ego.start.lane);
  }

  std::set<std::string> ids;
  if (root.Has("agents")) {
    for (const ConfigNode& node : root.ChildList("agents")) {
      AgentSpec agent = ReadAgent(node, world);
      if (!ids.insert(agent.id).second) throw node.Error("id", "duplicate agent id '" + agent.id + "'");
      scenario.agents.push_back(std::move(agent));
    }
  }
  root.RejectUnknownKeys();
  return scenario;
}

}  // namespace

Scenario LoadScenario(const std::string& path, const world::World& world) {
  return ReadScenario(ConfigNode::LoadFile(path), path, world);
}

Scenario LoadScenarioFromString(const std::string& yaml, const std::string& origin, const world::World& world) {
  return ReadScenario(ConfigNode::FromString(yaml, origin), origin, world);
}

world::AgentAppearance AppearanceOf(const AgentSpec& agent, const world::World& world) {
  const std::vector<world::Livery>& liveries = world::Liveries(agent.kind);
  if (agent.livery < 0 || agent.livery >= static_cast<int>(liveries.size())) {
    throw std::invalid_argument("AppearanceOf: agent '" + agent.id + "': livery " + std::to_string(agent.livery) +
                                " is out of range [0, " + std::to_string(liveries.size() - 1) + "]");
  }
  const auto material = world.materials.find(agent.material);
  if (material == world.materials.end()) {
    throw std::invalid_argument("AppearanceOf: agent '" + agent.id + "': no material '" + agent.material +
                                "' in world '" + world.name + "'");
  }
  world::AgentAppearance appearance;
  appearance.kind = agent.kind;
  appearance.size = agent.size;
  appearance.body = material->second;
  appearance.livery = agent.livery;
  if (agent.livery_paints_body) appearance.body.base_color = liveries[static_cast<std::size_t>(agent.livery)].body;
  if (agent.physical && agent.livery_paints_body) appearance.body = PhysicalBodyMaterial(agent.kind);
  return appearance;
}

world::Material PhysicalBodyMaterial(world::AgentKind kind) {
  world::Material body;
  body.reflectivity = 0.7;
  body.pattern_contrast = 1.0;
  if (kind == world::AgentKind::kPedestrian) {
    body.name = "physical_pedestrian";
    body.base_color = {0.9F, 0.4F, 0.05F};
    body.pattern_color = {0.1F, 0.1F, 0.12F};
    body.pattern = world::Pattern::kChecker;
    body.pattern_scale_m = 0.04;
  } else {
    body.name = "physical_vehicle";
    body.base_color = {0.05F, 0.5F, 0.55F};
    body.pattern_color = {0.9F, 0.88F, 0.75F};
    body.pattern = world::Pattern::kStripes;
    body.pattern_scale_m = 0.08;
  }
  return body;
}

void MakeAgentsPhysical(Scenario& scenario) {
  for (AgentSpec& agent : scenario.agents) agent.physical = true;
}

bool HasPhysicalAgents(const Scenario& scenario) {
  for (const AgentSpec& agent : scenario.agents) {
    if (agent.physical) return true;
  }
  return false;
}

std::pair<std::string, std::string> ScenarioWorldPaths(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  return {ResolveRelativeTo(path, root.Get<std::string>("world")),
          ResolveRelativeTo(path, root.Get<std::string>("physical", std::string()))};
}

}  // namespace svr::scenario
