#pragma once

// The scenario's physical agents in the gateway's sim source: a ScenarioRunner over the
// physical world P, holding only the agents marked physical, stepped against the robot's true
// state in P and placing them in the PhysicalSim, whose camera and lidar then see them and
// whose ego they stop on contact. Triggers (distance, TTC, ahead of ego) use the robot's true
// pose in P, as a human challenger watching the real robot would.

#include <cstddef>
#include <memory>
#include <vector>

#include "svr/scenario/scenario.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/sim/physical_sim.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world.h"

namespace svr::gateway {

class SimAgents {
 public:
  /// Adds the physical agents of @p scenario (loaded against @p physical) to @p sim at their
  /// initial poses. @p physical and @p sim must outlive this object.
  /// @throws std::invalid_argument from ScenarioRunner and PhysicalSim::AddAgent.
  SimAgents(const scenario::Scenario& scenario, const world::World& physical, const vehicle::VehicleParams& params,
            sim::PhysicalSim& sim);

  /// Advances the agents by @p dt_s against sim.state() and places them in the sim.
  /// @throws std::invalid_argument if dt_s <= 0 or not finite.
  void Step(double dt_s);

  /// Number of physical agents (0: Step does nothing).
  std::size_t size() const { return runner_ ? runner_->agents().size() : 0; }
  const scenario::ScenarioRunner* runner() const { return runner_.get(); }

 private:
  void Place();

  sim::PhysicalSim& sim_;
  std::unique_ptr<scenario::ScenarioRunner> runner_;
};

}  // namespace svr::gateway
