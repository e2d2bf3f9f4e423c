#include "svr/policy/policy.h"

#include <cmath>
#include <stdexcept>

#include "svr/policy/expert_driver.h"

namespace svr::policy {

std::vector<std::string> PolicyNames() { return {"cruise", "expert"}; }

std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyContext& context) {
  const std::vector<std::string> names = PolicyNames();
  bool known = false;
  std::string list;
  for (const std::string& n : names) {
    known = known || n == name;
    list += (list.empty() ? "" : ", ") + n;
  }
  if (!known) {
    throw std::invalid_argument("unknown policy '" + name + "'; known policies: " + list +
                                " (the learned policy 'cil' needs a model: svr::policy::CilPolicy)");
  }
  if (context.route == nullptr) {
    throw std::invalid_argument("policy '" + name + "' needs a route (PolicyContext::route is null)");
  }
  ExpertConfig config;
  config.target_speed_mps = context.target_speed_mps;
  if (name == "expert") return std::make_unique<ExpertDriver>(*context.route, context.params, config);
  return std::make_unique<CruiseDriver>(*context.route, context.params, config);
}

std::vector<Obstacle> ObstaclesFrom(const std::vector<scenario::AgentState>& agents) {
  std::vector<Obstacle> obstacles;
  obstacles.reserve(agents.size());
  for (const scenario::AgentState& agent : agents) {
    Obstacle obstacle;
    obstacle.id = agent.id;
    obstacle.pose = {agent.footprint.center.x(), agent.footprint.center.y(), agent.footprint.yaw};
    obstacle.size = {2 * agent.footprint.half_length, 2 * agent.footprint.half_width};
    obstacle.velocity_W = agent.speed_mps * Eigen::Vector2d(std::cos(agent.pose.yaw), std::sin(agent.pose.yaw));
    obstacles.push_back(obstacle);
  }
  return obstacles;
}

PolicyInput PrivilegedInput(const scenario::ScenarioRunner& runner, const world::World& world,
                            const vehicle::VehicleState& ego) {
  PolicyInput input;
  input.time_s = runner.time_s();
  input.ego_pose = {ego.x, ego.y, ego.yaw};
  input.ego_speed_mps = ego.speed;
  input.obstacles = ObstaclesFrom(runner.agents());
  for (const world::TrafficLight& light : world.traffic_lights) input.lights[light.id] = runner.LightStateOf(light.id);
  return input;
}

}  // namespace svr::policy
