#include "svr/gateway/sim_agents.h"

namespace svr::gateway {

SimAgents::SimAgents(const scenario::Scenario& scenario, const world::World& physical,
                     const vehicle::VehicleParams& params, sim::PhysicalSim& sim)
    : sim_(sim) {
  scenario::Scenario physical_only = scenario;
  physical_only.agents.clear();
  for (const scenario::AgentSpec& agent : scenario.agents) {
    if (agent.physical) physical_only.agents.push_back(agent);
  }
  if (physical_only.agents.empty()) return;
  runner_ = std::make_unique<scenario::ScenarioRunner>(physical_only, physical, params);
  const scenario::Scenario& spec = runner_->scenario();
  for (std::size_t i = 0; i < spec.agents.size(); ++i) {
    sim_.AddAgent(spec.agents[i].id, scenario::AppearanceOf(spec.agents[i], physical), runner_->agents()[i].instance);
  }
  Place();
}

void SimAgents::Step(double dt_s) {
  if (!runner_) return;
  runner_->Step(dt_s, sim_.state());
  Place();
}

void SimAgents::Place() {
  std::vector<world::Pose2> X_physical_agent;
  for (const scenario::AgentState& agent : runner_->agents()) X_physical_agent.push_back(agent.pose);
  sim_.SetAgentPoses(X_physical_agent);
}

}  // namespace svr::gateway
