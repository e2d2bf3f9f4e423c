#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "svr/scenario/scenario.h"
#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world.h"

namespace svr::scenario {

/// Where an agent is at one instant.
struct AgentState {
  std::string id;
  world::InstanceId instance = world::kNoInstance;  ///< its id in rendered instance buffers
  AgentSpec::Kind kind = AgentSpec::Kind::kVehicle;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  world::Pose2 pose;  ///< X_world_agent of the agent's centre on the ground
  double speed_mps = 0;
  vehicle::Footprint footprint;
  /// Gap between this agent's footprint and the ego's at the last step, m (0 when touching).
  double ego_distance_m = std::numeric_limits<double>::infinity();
  /// Time to contact with the ego at the current closing speed of their gap, s; +inf when the
  /// gap is not shrinking (or before the first step).
  double time_to_collision_s = std::numeric_limits<double>::infinity();
  /// AgentSpec::physical: the agent lives in the physical world. Its pose is still in the
  /// runner's world frame (the world the runner was given); renderers of the twin skip it.
  bool physical = false;
};

/// Two footprints that overlapped at `time_s`; `other` is an agent id or a static object id.
struct Collision {
  double time_s = 0;
  std::string first;   ///< "ego" or an agent id
  std::string other;
};

/// Runs the scripted agents of a scenario against the ego's motion. Deterministic: the same
/// scenario and the same ego trajectory give the same agent trajectories.
///
/// Lane agents drive along world::LaneTravelPath of their lane at their current speed,
/// move between lanes of the same direction with a smooth lateral blend when told to, and,
/// if they obey lights, brake to stop at a stop line whose light is red or yellow (the stop
/// lines of their starting lane: after a lane change on a curved road the stop point is
/// approximate).
/// Waypoint agents (pedestrians, say) walk the polyline at their speed.
/// The lowest instance id no static object of @p world uses: the first agent's (agents count
/// up from it), so instance masks and lidar returns tell agents from the world.
/// @throws std::invalid_argument if the world uses every 16-bit id.
world::InstanceId FirstAgentInstance(const world::World& world);

class ScenarioRunner {
 public:
  /// @param world the world the scenario was loaded against (twin or physical: the agents
  ///        use its lane geometry, so they stay aligned with the world they are drawn in).
  /// @param first_instance instance id given to the first agent; later agents count up.
  ///        Pick it above every static object's id.
  ScenarioRunner(Scenario scenario, const world::World& world, const vehicle::VehicleParams& ego_params,
                 world::InstanceId first_instance);
  /// The same with the first agent at FirstAgentInstance(world), as every SVR program uses.
  ScenarioRunner(Scenario scenario, const world::World& world, const vehicle::VehicleParams& ego_params);
  ~ScenarioRunner();
  ScenarioRunner(ScenarioRunner&&) noexcept;
  ScenarioRunner(const ScenarioRunner&) = delete;
  ScenarioRunner& operator=(const ScenarioRunner&) = delete;

  /// Advances the agents by @p dt seconds given the ego's state at the new time, fires the
  /// events whose triggers hold, and records collisions (ego-agent, agent-agent, ego-static).
  /// @throws std::invalid_argument if dt <= 0 or not finite.
  void Step(double dt, const vehicle::VehicleState& ego);

  double time_s() const { return time_s_; }
  bool finished() const { return time_s_ >= scenario_.duration_s; }
  const Scenario& scenario() const { return scenario_; }
  const std::vector<AgentState>& agents() const { return states_; }
  /// Every collision so far, the first of each pair only (a pair that keeps touching counts once).
  const std::vector<Collision>& collisions() const { return collisions_; }
  /// Ids of the events that have fired, as "agent/event", in firing order.
  const std::vector<std::string>& fired_events() const { return fired_; }
  /// The state of traffic light @p id now. @throws std::out_of_range for an unknown id.
  world::LightState LightStateOf(const std::string& id) const;

  /// The ego's initial state from the scenario (rear axle on the lane centre, heading along it).
  static vehicle::VehicleState InitialEgoState(const Scenario& scenario, const world::World& world,
                                               const vehicle::VehicleParams& params);

 private:
  struct AgentRuntime;
  void StepAgent(AgentRuntime& agent, double dt, const vehicle::VehicleState& ego);
  bool TriggerHolds(const AgentRuntime& agent, const Trigger& trigger, const vehicle::VehicleState& ego) const;
  void UpdateState(AgentRuntime& agent);
  void CheckCollisions(const vehicle::VehicleState& ego);

  Scenario scenario_;
  const world::World& world_;
  vehicle::VehicleParams ego_params_;
  std::vector<AgentRuntime> agents_;
  std::vector<AgentState> states_;
  std::vector<vehicle::Footprint> static_footprints_;
  std::vector<std::string> static_ids_;
  std::vector<Collision> collisions_;
  std::map<std::string, bool> touching_;  // pair key -> overlapping at the last step
  std::vector<std::string> fired_;
  double time_s_ = 0;
};

}  // namespace svr::scenario
