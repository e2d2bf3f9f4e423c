#pragma once

// The in-process loop harness (DESIGN.md "The in-process loop harness"): the robot in the
// physical stand-in world (svr::sim::PhysicalSim with its sensors), the scenario's agents in
// the twin (svr::scenario::ScenarioRunner, first agent instance by FirstAgentInstance), a
// driver behind svr::policy::Policy and an EpisodeMonitor, stepped at a fixed control rate
// without DDS. Deterministic for a config (seeds included); as fast as the CPU allows.
//
// One Step is one control period T = 1 / control_rate_hz:
//   1. the physical world advances by T; every sample due goes to the caller's sink (a
//      colocation method, a recorder, a synthesis pipeline);
//   2. while the robot rests (rest_s) it brakes and nothing else happens;
//   3. otherwise the agents step by T against the ego's true pose in the twin
//      (X_virtual_base of the latest ground truth: privileged, the same for every observer);
//      physical agents (scenario::AgentSpec::physical) are then placed in the physical world
//      at X_physical_virtual * their twin pose, where the next period's sensors see them;
//   4. the episode monitor scores the ego in the twin, with the physical world's contacts
//      (PhysicalSim::contacts(): walls, boxes, physical agents) merged in;
//   5. the policy decides from the agents and lights (a privileged driver's only), the route
//      planner's command at the ego (policy::RouteProgress, as the policy node's) and the
//      newest camera image SetCameraImage gave; its actuators apply from the next physics step.
//
// Frames: P the physical world, V the twin (p_P = X_physical_virtual * p_V), B the base.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "svr/base/time.h"
#include "svr/eval/delayed_policy.h"
#include "svr/eval/steering_noise.h"
#include "svr/eval/stop_and_go.h"
#include "svr/policy/control_state.h"
#include "svr/policy/policy.h"
#include "svr/scenario/episode_monitor.h"
#include "svr/scenario/route.h"
#include "svr/scenario/scenario.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/sim/physical_sim.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/perturbation.h"
#include "svr/world/world.h"

namespace svr::eval {

struct LoopConfig {
  /// The scenario file (any path): it names its twin world and, optionally, the physical
  /// world's perturbation (scenario::ScenarioWorldPaths).
  std::string scenario_path;
  /// false: the physical world is the twin moved by the perturbation's calibration offset
  /// only, without its per-object errors and removed or added objects.
  bool as_built = true;
  /// The physical world's sensors, rates and noise; start_ns is the loop's time origin.
  /// Only ground truth is needed by the loop itself (the ego's pose for agents and driver).
  sim::PhysicalSimConfig sim;
  double control_rate_hz = 20;  ///< policy and agents, Hz in [1, physics rate]
  double rest_s = 0;            ///< s >= 0 the robot stands braked first (IMU initialisation)
  double duration_s = 0;        ///< s >= 0 after the rest; 0 = the scenario's duration
  /// The robot starts standing, as a real robot does, instead of at the scenario's ego speed.
  bool start_at_rest = true;
  /// policy::MakePolicy name of the driver, used when the constructor gets no policy.
  std::string driver = "expert";
  /// m, >= 0: a junction's route command is given this far before it
  /// (PolicyNodeConfig::announce_distance_m, same default).
  double announce_distance_m = 1.5;
  /// Whether a privileged driver is told the traffic lights' states. Off for the labels of a
  /// camera-only learner (DatasetBuildConfig::expert_obeys_lights): a label must follow from
  /// what the camera shows, and a near-side light is out of its view at the stop line.
  bool driver_sees_lights = true;
  /// Lateness of the driver (DelayedPolicy), for testing it as on a loaded machine; none by default.
  PolicyDelay policy_delay;
  /// Make every agent of the scenario physical (scenario::MakeAgentsPhysical): the paper's
  /// Table II protocol, a physical obstacle the network never trained on, from the shipped
  /// scenarios. Agents marked `physical: true` in the file are physical either way.
  bool agents_physical = false;
  /// Steering perturbations for recovery data (NoisySteeringPolicy, applied after the delay);
  /// the driver's own decision stays available as ClosedLoop::label().
  std::optional<SteeringNoiseConfig> steering_noise;
  /// Stops for longitudinal recovery data (StopAndGoPolicy, outside the steering noise); the
  /// label stays the driver's own decision.
  std::optional<StopAndGoConfig> stop_and_go;
  /// Applied to the scenario after it is loaded, to the twin's and the physical world's copy
  /// alike (seeded variation of timing, speeds and starts for data collection). It must keep
  /// the scenario valid: the loader has checked it already.
  std::function<void(scenario::Scenario&)> edit_scenario;
  /// Applied to the physical world's perturbation before it is applied to the twin (an empty
  /// one when the scenario names none): appearance variation for data collection.
  std::function<void(world::Perturbation&)> edit_physical;

  /// @throws std::invalid_argument naming the field and its value (policy_delay's and
  ///   steering_noise's too).
  void Validate() const;

  /// A physical world that simulates only the ground truth (no lidar, IMU, camera, odometry
  /// or clock): a loop of agents and driver alone, for tests and pictures.
  static sim::PhysicalSimConfig TruthOnly();

  /// A drive of @p scenario_path seen through the camera alone: TruthOnly() plus the camera at
  /// @p camera_rate_hz, the robot first standing braked for @p rest_s, at most @p duration_s
  /// (0: the scenario's), started at rest. What datasets and evaluations drive.
  static LoopConfig CameraDrive(const std::string& scenario_path, double camera_rate_hz, double rest_s,
                                double duration_s);
};

class ClosedLoop {
 public:
  /// Loads the scenario, its twin and physical worlds, places the robot at the start of its
  /// lane in the physical world and builds the driver (@p policy, or config.driver from the
  /// route, the vehicle and the scenario's target speed).
  /// @throws std::invalid_argument for the config (Validate) or an unknown driver;
  ///   svr::ConfigError from the world, perturbation and scenario loaders.
  explicit ClosedLoop(const LoopConfig& config, std::unique_ptr<policy::Policy> policy = nullptr);
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// The camera image the driver sees from the next decision on (PolicyInput::camera):
  /// @p rgb (RGB, shared, not copied: the caller must not write into it afterwards) captured
  /// at @p stamp_ns on the physical sim's clock (CameraSample::stamp_ns). A non-privileged
  /// driver judges its age against the decision's time (PolicyInput::now_ns = sim time).
  void SetCameraImage(cv::Mat rgb, Nanoseconds stamp_ns);

  /// Puts the ego on its route at arc length @p s_m (where an evaluation's intervention
  /// carries it), heading along it, standing (PhysicalSim::PlaceVehicle), and tells the route
  /// trackers (the episode monitor's and the route planner's) so they follow. A driver's own
  /// tracker is not told: the expert is never carried, the learned driver has none.
  /// @throws std::invalid_argument for a non-finite @p s_m.
  void PlaceEgoOnRoute(double s_m);

  /// One control period (the recipe above); samples go to @p sink when given.
  /// @returns false, doing nothing, once the end time has been reached.
  bool Step(sim::SimSink* sink = nullptr);
  bool finished() const;

  /// Loop time since the start, s (rest included).
  double time_s() const;
  /// Whether the robot is still resting (nothing but the physical world has moved).
  bool resting() const;
  /// The end of the loop, s since the start (rest + duration).
  double end_s() const { return end_s_; }
  const LoopConfig& config() const { return config_; }

  const world::World& twin() const { return twin_; }
  const world::World& physical() const { return physical_; }
  const scenario::Scenario& scenario() const { return scenario_; }
  const scenario::Route& route() const { return *route_; }
  const scenario::ScenarioRunner& runner() const { return *runner_; }
  const scenario::EpisodeMonitor& monitor() const { return *monitor_; }
  const sim::PhysicalSim& physical_sim() const { return *sim_; }
  const vehicle::VehicleParams& params() const { return params_; }
  const policy::Policy& policy() const { return *policy_; }
  /// The start of the ego's lane in the twin (where a colocation method starts from).
  const vehicle::VehicleState& twin_start() const { return twin_start_; }

  /// The latest ground truth (none before the first sample).
  const std::optional<sim::GroundTruthEvent>& truth() const { return truth_; }
  /// The ego in the twin at the latest ground truth: x, y, yaw of X_virtual_base, speed and
  /// the rest of the physical state. @throws std::logic_error before the first ground truth.
  vehicle::VehicleState ego_in_twin() const;
  /// The last decision of the driver (default before the first).
  const policy::DriveDecision& decision() const { return decision_; }
  /// The route planner at the ego's last decision (PolicyInput::command's source).
  const policy::RouteProgress& route_progress() const { return *route_progress_; }
  /// The driver's own last decision: decision() without the steering perturbation (the label
  /// a dataset records); equal to decision() without LoopConfig::steering_noise.
  const policy::DriveDecision& label() const { return label_; }

 private:
  class TruthTap;
  // Physical agents to their twin pose mapped into P; the physical world's new contacts to
  // the monitor, in the runner's clock.
  void PlacePhysicalAgents();
  void ReportPhysicalContacts();

  LoopConfig config_;
  world::World twin_;
  world::World physical_;
  scenario::Scenario scenario_;
  vehicle::VehicleParams params_;
  vehicle::VehicleState twin_start_;
  std::unique_ptr<scenario::Route> route_;
  std::unique_ptr<scenario::ScenarioRunner> runner_;
  std::unique_ptr<scenario::EpisodeMonitor> monitor_;
  std::unique_ptr<policy::RouteProgress> route_progress_;
  std::optional<policy::CameraImage> camera_;
  std::unique_ptr<policy::Policy> policy_;
  std::unique_ptr<sim::PhysicalSim> sim_;
  std::optional<sim::GroundTruthEvent> truth_;
  policy::DriveDecision decision_;
  policy::DriveDecision label_;
  NoisySteeringPolicy* noisy_ = nullptr;  // inside policy_ when steering_noise is set
  StopAndGoPolicy* stop_and_go_ = nullptr;  // inside policy_ when stop_and_go is set
  std::vector<std::size_t> physical_agents_;  // indices into runner_->agents(), in sim agent order
  std::vector<scenario::PhysicalContact> physical_contacts_;
  std::int64_t period_ns_ = 0;
  double end_s_ = 0;
};

}  // namespace svr::eval
