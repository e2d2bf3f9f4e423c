#pragma once

// A scenario: the ego's start and route and scripted agents with triggered events, as
// plain data loaded from YAML (format in docs/worlds.md, "Scenarios"). The paper's three
// NHTSA pre-crash cases ship in deploy/scenarios/.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/world/agent_appearance.h"
#include "svr/world/world.h"

namespace svr::scenario {

/// A place on a lane: arc length along the lane in its direction of travel.
struct LanePosition {
  world::LaneRef lane;
  double s_m = 0;  ///< >= 0, along world::LaneTravelPath(road, lane)
};

/// When an event fires. Exactly one condition is set.
struct Trigger {
  enum class Kind {
    kTime,               ///< scenario time >= value (s)
    kEgoDistanceBelow,   ///< distance from the agent's centre to the ego's rear axle < value (m)
    kTimeToCollisionBelow,  ///< ego closing on the agent (or the agent on the ego) with TTC < value (s)
    kAheadOfEgo,         ///< agent ahead of the ego by >= value (m), both projected on the agent's path
    kLightState,         ///< traffic light `light` shows `state`
    kAfterEvent,         ///< event `event` of this agent fired at least value (s) ago
  };
  Kind kind = Kind::kTime;
  double value = 0;
  std::string light;
  world::LightState state = world::LightState::kRed;
  std::string event;
};

/// What an event does to its agent.
struct Action {
  enum class Kind {
    kSetSpeed,    ///< accelerate or decelerate at accel_mps2 to speed_mps
    kChangeLane,  ///< move to lane `lane` of the same road over duration_s, keeping s
    kStop,        ///< brake at accel_mps2 to standstill
  };
  Kind kind = Kind::kSetSpeed;
  double speed_mps = 0;
  double accel_mps2 = 1.0;  ///< > 0, magnitude
  int lane = 0;
  double duration_s = 1.0;  ///< > 0
};

struct Event {
  std::string id;
  Trigger when;
  Action action;
};

struct AgentSpec {
  using Kind = world::AgentKind;
  std::string id;
  Kind kind = Kind::kVehicle;
  Eigen::Vector3d size{0.32, 0.22, 0.25};  ///< m; a LIMO-sized vehicle by default
  std::string material = "agent_vehicle";  ///< the body's material (AgentAppearance::body)
  /// Index into world::Liveries(kind): the colours of the other parts, and of the body when
  /// livery_paints_body. The loader sets it from `livery` or world::DefaultLivery(kind, id).
  int livery = 0;
  /// The livery's body colour replaces the material's: true unless the file names a material.
  bool livery_paints_body = true;
  /// Exactly one of: follow a lane from a start position, or walk/drive waypoints.
  std::optional<LanePosition> start;
  std::vector<Eigen::Vector2d> waypoints;  ///< >= 2 when used
  bool loop = false;                       ///< waypoints: start over at the end
  double speed_mps = 0;                    ///< initial speed, >= 0
  bool obeys_lights = false;               ///< lane agents: stop at a red or yellow stop line
  /// Where the agent exists. false (virtual): in the twin only, composited into the camera by
  /// the virtual world, as the agents the network trains on. true (physical): a real obstacle
  /// vehicle in the physical world, seen by the robot's own camera and lidar and able to stop
  /// it on contact (sim::PhysicalSim), absent from the twin's renders; driven by the same
  /// runner logic (the paper's human challenger of Table II).
  bool physical = false;
  std::vector<Event> events;
};

struct EgoSpec {
  LanePosition start;
  double speed_mps = 0;
  double target_speed_mps = 0.5;  ///< cruise speed of the expert driver, > 0
  /// Lanes the ego drives through, in order, starting with start.lane. The expert derives
  /// its high-level commands (left/right/straight) from the turns between them.
  std::vector<world::LaneRef> route;
};

struct Scenario {
  std::string name;
  std::string source_path;
  std::string world_path;    ///< resolved relative to the scenario file
  std::string physical_path; ///< perturbation file for the physical stand-in, may be empty
  double duration_s = 30;    ///< > 0
  std::uint64_t seed = 1;
  EgoSpec ego;
  std::vector<AgentSpec> agents;
};

/// Reads a scenario and checks every lane, light and event reference against @p world.
/// @throws svr::ConfigError naming the file, the key path and the reason.
Scenario LoadScenario(const std::string& path, const world::World& world);
Scenario LoadScenarioFromString(const std::string& yaml, const std::string& origin, const world::World& world);

/// How @p agent looks in @p world: its kind, size and livery, and as body its material in
/// @p world, painted with the livery's body colour if agent.livery_paints_body. A physical
/// agent that names no material wears PhysicalBodyMaterial(kind) instead (livery trim kept),
/// so it looks unlike every virtual agent the network trained on.
/// @throws std::invalid_argument if the material is not in @p world or the livery index is
///   out of range (LoadScenario has checked both for the world it loaded against).
world::AgentAppearance AppearanceOf(const AgentSpec& agent, const world::World& world);

/// The body of a physical agent that names no material: "physical_vehicle", teal with
/// cream racing stripes 8 cm apart, or "physical_pedestrian", orange checks; no livery of
/// world::Liveries has a pattern, so neither looks like a virtual agent. Lidar reflectivity
/// 0.7 (a real car's gloss paint is brighter to a lidar than the virtual 0.5 default).
world::Material PhysicalBodyMaterial(world::AgentKind kind);

/// Marks every agent of @p scenario physical: the shipped scenarios run with a physical
/// obstacle vehicle, without new files (eval::LoopConfig::agents_physical, the gateway's
/// `sim.agents: all`). Appearances follow AppearanceOf's rule for physical agents.
void MakeAgentsPhysical(Scenario& scenario);

/// Whether any agent of @p scenario is physical.
bool HasPhysicalAgents(const Scenario& scenario);

/// Only the world and perturbation paths, to know which world to load first.
/// @throws svr::ConfigError as LoadScenario.
std::pair<std::string, std::string> ScenarioWorldPaths(const std::string& path);

}  // namespace svr::scenario
