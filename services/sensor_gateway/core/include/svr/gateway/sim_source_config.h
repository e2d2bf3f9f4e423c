#pragma once

// Configuration of the sensor gateway's `sim` source, read from YAML, and the world setup it
// names. Every key is optional except the world: either `scenario` (which names its world
// and perturbation) or `world` with an optional `physical` perturbation. Paths are relative to
// the configuration file.
//
//   scenario: ../scenarios/car_following.yaml   # or world: + physical:
//   agents: physical           # only with `scenario`: physical | all | none (below)
//   initial_pose: {x: 0, y: 0, yaw_deg: 0}       # only with `world`: the start in P
//   start_time_ns: 0           # simulated time of the start
//   real_time_factor: 1.0      # 0 = as fast as possible
//   max_lag_s: 0.05            # pacer overrun threshold
//   seed: 1                    # one seed for every sensor's noise
//   noise: realistic           # realistic | ideal
//   physics_rate_hz: 200
//   base_height_m: 0
//   stop_on_contact: true      # walls and physical agents stop the robot (PhysicalSimConfig)
//   threads: 0                 # ray-casting threads, 0 = all cores
//   imu:            {enabled: true, rate_hz: 200}
//   lidar:          {enabled: true, rate_hz: 20, model: spinning16}   # spinning16 | planar2d
//   camera:         {enabled: true, rate_hz: 15, width: 320, height: 240}
//   wheel_odometry: {enabled: true, rate_hz: 50}
//   ground_truth:   {enabled: true, rate_hz: 100}
//   clock:          {enabled: true, rate_hz: 100}

#include <cstdint>
#include <optional>
#include <string>

#include "svr/base/config.h"
#include "svr/sim/physical_sim.h"
#include "svr/gateway/real_time_pacer.h"
#include "svr/scenario/scenario.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world.h"

namespace svr::gateway {

/// Which agents of the scenario the sim drives in the physical world, as obstacles its
/// camera and lidar see and the robot can hit (sim::PhysicalSim::AddAgent).
enum class SimAgentSelection {
  kPhysical,  ///< `physical`: the agents the scenario marks `physical: true` (the default)
  kAll,       ///< `all`: every agent (scenario::MakeAgentsPhysical), the paper's Table II protocol
  kNone,      ///< `none`: no agent, whatever the scenario marks
};

struct SimSourceConfig {
  std::string scenario_path;  ///< absolute or relative to the working directory; "" if world_path
  std::string world_path;     ///< "" if scenario_path
  std::string physical_path;  ///< perturbation; "" = the twin itself is the physical world
  world::Pose2 initial_pose;  ///< start in P when there is no scenario
  SimAgentSelection agents = SimAgentSelection::kPhysical;  ///< with a scenario only
  /// The robot starts standing (speed 0) instead of at the scenario's ego speed, as a real
  /// robot does; colocation needs it to initialise from a static IMU interval.
  bool start_at_rest = false;
  std::uint64_t seed = 1;
  sim::NoisePreset noise = sim::NoisePreset::kRealistic;
  RealTimePacerConfig pacer;
  /// Rates, enable flags and models, with the seed and noise preset already applied.
  sim::PhysicalSimConfig sim;

  /// Reads the keys above from `root` and checks every value; rejects unknown keys.
  /// @throws svr::ConfigError naming the file, key and line for an unknown key, a value of
  ///   the wrong type or out of range, both or neither of scenario and world, or physical or
  ///   initial_pose given with scenario, or agents given without it.
  static SimSourceConfig FromConfig(const ConfigNode& root);
  /// FromConfig(ConfigNode::LoadFile(path)).
  static SimSourceConfig LoadFile(const std::string& path);
};

/// What sim::PhysicalSim needs besides its config.
struct SimWorldSetup {
  world::World physical;  ///< the physical world (X_physical_virtual set)
  vehicle::VehicleState initial_state;  ///< in P
  /// Loaded against the physical world; AgentSpec::physical set by config.agents.
  std::optional<scenario::Scenario> scenario;
};

/// Loads the world (and perturbation, and scenario) the config names. With a scenario the
/// initial state is ScenarioRunner::InitialEgoState in the physical world (the robot starts
/// on the lane as built), else config.initial_pose at rest.
/// @throws svr::ConfigError from the world, perturbation and scenario loaders.
SimWorldSetup LoadSimWorld(const SimSourceConfig& config, const vehicle::VehicleParams& params);

}  // namespace svr::gateway
