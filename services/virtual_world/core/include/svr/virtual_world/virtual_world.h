#pragma once

// The digital twin: the scenario's world (the twin, never its physical perturbation) with the
// scenario's scripted agents, stepped on the virtual world service's own tick and rendered
// from the ego's virtual pose. The node feeds it the pose colocation estimates and publishes
// what it returns; nothing here knows about DDS.
//
// Frames: V is the twin's world frame (svr/world/world.h); B the ego's base frame at the rear
// axle (svr/vehicle/bicycle.h); sensor mounts are the configs' X_base_lidar / X_base_camera.
//
// Time: Step() takes the service's clock in ns. The first Step with an ego pose starts the
// scenario (scenario time 0 at that tick, agents at their initial poses); each later Step
// advances the ScenarioRunner by the time since the previous Step. Renders take their own
// time but show the agents where the last Step left them (the scene cannot move agents
// during a lidar sweep: at 0.8 m/s and 10 Hz a sweep's agent is up to 8 cm off).
//
// The ego is not in the scene: its sensors cannot see its own body.
//
// Not thread-safe: Step, the renders and StaticMap() must be called from one thread (the
// scene's agent transforms are shared by all of them).

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "svr/geometry/lidar_point.h"
#include "svr/scenario/scenario.h"
#include "svr/virtual_world/pose_sample.h"
#include "svr/virtual_world/static_map_sampler.h"
#include "svr/virtual_world/virtual_world_config.h"
#include "svr/world/world.h"

namespace svr::scenario {
class ScenarioRunner;
}  // namespace svr::scenario

namespace svr::virtual_world {

/// A scripted agent as the twin's sensors see it.
struct Obstacle {
  std::string id;
  world::InstanceId instance = world::kNoInstance;  ///< its value in instance masks and lidar returns
  scenario::AgentSpec::Kind kind = scenario::AgentSpec::Kind::kVehicle;
  /// X_virtual_obstacle at the centre of the box (z = height / 2), yaw = heading.
  Eigen::Isometry3d X_virtual_obstacle = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< m: length (x), width (y), height (z)
  /// m/s in V: the displacement over the last tick / its duration (includes a lane change's
  /// sideways motion); speed * heading before the first tick.
  Eigen::Vector3d velocity_virtual = Eigen::Vector3d::Zero();
  double speed_mps = 0;  ///< the runner's speed along the agent's path
  double ego_distance_m = std::numeric_limits<double>::infinity();       ///< footprint gap to the ego
  double time_to_collision_s = std::numeric_limits<double>::infinity();  ///< +inf unless closing
};

struct TrafficLightStatus {
  std::string id;
  std::string stop_line;  ///< id of the stop line it governs
  Eigen::Vector2d stop_line_right_virtual = Eigen::Vector2d::Zero();  ///< ends of the painted bar, V
  Eigen::Vector2d stop_line_left_virtual = Eigen::Vector2d::Zero();
  world::LightState state = world::LightState::kRed;
  /// s until the light shows a different state; +inf if every phase has the same state.
  double time_to_change_s = std::numeric_limits<double>::infinity();
};

/// A contact of the ego with an agent or a static object, the first tick of each contact.
struct CollisionEvent {
  std::int64_t t_ns = 0;   ///< service time of the tick that detected it
  double time_s = 0;       ///< scenario time
  std::string other;       ///< agent or static object id
  bool other_is_agent = true;
  /// p_virtual_contact on the ground: for an agent, the mean of the footprint corners (of
  /// either body) that lie inside the other footprint, or the midpoint of the two centres if
  /// none does (as for a crossing); for a static object, the ego footprint's centre.
  Eigen::Vector2d position_virtual = Eigen::Vector2d::Zero();
  /// Least time-to-collision the runner reported for this agent over the ticks of the
  /// kTtcWindowS before contact (the contact tick itself excluded); +inf if it never closed
  /// in, or for a static object.
  double min_ttc_before_s = std::numeric_limits<double>::infinity();
};

enum class ScenarioPhase {
  kWaitingForEgo,  ///< no ego pose yet: the scenario has not started
  kRunning,
  kFinished,       ///< scenario time reached duration_s: agents are frozen
};

const char* ToString(ScenarioPhase phase);

struct FiredEvent {
  std::string id;  ///< "agent/event"
  double time_s = 0;  ///< scenario time of the tick it fired on
};

struct ScenarioStatus {
  ScenarioPhase phase = ScenarioPhase::kWaitingForEgo;
  double time_s = 0;            ///< scenario time
  double duration_s = 0;
  std::int64_t start_t_ns = 0;  ///< service time of scenario time 0 (valid once running)
  std::vector<FiredEvent> fired_events;   ///< in firing order
  std::vector<CollisionEvent> collisions; ///< every ego contact so far
};

/// What one Step changed, for the node to publish as events.
struct StepResult {
  ScenarioPhase phase = ScenarioPhase::kWaitingForEgo;
  std::vector<FiredEvent> new_events;
  std::vector<CollisionEvent> new_collisions;
  /// The ego pose was missing on a running tick and the last one was held.
  bool held_ego_pose = false;
};

struct LidarRender {
  std::int64_t stamp_ns = 0;  ///< scan start; point time offsets are relative to it
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();   ///< at stamp_ns
  Eigen::Isometry3d X_virtual_lidar = Eigen::Isometry3d::Identity();  ///< the cloud's frame
  std::vector<svr::LidarPoint> points;          ///< in the lidar frame at stamp_ns, as measured
  std::vector<world::InstanceId> instances;     ///< ground truth per point
};

struct CameraRender {
  std::int64_t stamp_ns = 0;
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_virtual_camera = Eigen::Isometry3d::Identity();  ///< optical frame
  cv::Mat rgb;        ///< CV_8UC3, R G B
  cv::Mat depth;      ///< CV_32FC1, m along the optical axis; 0 = nothing
  cv::Mat instances;  ///< CV_16UC1; 0 = nothing, else a static object's or an Obstacle's instance
};

class VirtualWorld {
 public:
  /// Window before a contact over which the least TTC is reported, s.
  static constexpr double kTtcWindowS = 3.0;

  /// The pose of the base at a time (ns, the Step clock) for a lidar sweep.
  using PoseAtNs = std::function<Eigen::Isometry3d(std::int64_t t_ns)>;

  /// Loads config.scenario_path and its twin world.
  /// @throws svr::ConfigError for an invalid config (config.Validate()) or an unreadable or
  ///   invalid scenario or world file; std::invalid_argument for geometry the scene cannot
  ///   build.
  explicit VirtualWorld(const VirtualWorldConfig& config);

  /// From an already loaded twin and a scenario loaded against it (config.scenario_path is
  /// not read). @throws as above.
  VirtualWorld(world::World twin, scenario::Scenario scenario, const VirtualWorldConfig& config);

  ~VirtualWorld();
  VirtualWorld(VirtualWorld&&) noexcept;
  VirtualWorld& operator=(VirtualWorld&&) noexcept;

  /// One tick at service time @p t_ns with the ego's virtual pose (nullopt if colocation has
  /// none). Before the first pose: phase kWaitingForEgo, nothing moves and the time is not
  /// recorded (the first pose may start the scenario at the time of a pose-less tick). The first pose starts
  /// the scenario (no runner step); later ticks step the runner by (t_ns - previous) and move
  /// the agents in the scene. A running tick without a pose holds the last one. After
  /// kFinished nothing moves. The ego's planar state is taken from the pose: x, y, yaw of B,
  /// speed = velocity along B's x.
  /// @throws std::invalid_argument if @p t_ns is not after the previous Step's time (the
  ///   message gives both), or the pose is not finite.
  StepResult Step(std::int64_t t_ns, const std::optional<PoseSample>& ego);

  /// Agents now (empty of motion before the scenario starts: their initial poses).
  const std::vector<Obstacle>& obstacles() const;
  /// Every traffic light at the current scenario time.
  std::vector<TrafficLightStatus> TrafficLights() const;
  const ScenarioStatus& status() const;

  /// A noise-free sweep starting at @p t_ns, each column cast from @p X_virtual_base_at its
  /// firing time (called in column order from this thread).
  /// @throws std::logic_error if the lidar is disabled in the config.
  LidarRender RenderLidar(std::int64_t t_ns, const PoseAtNs& X_virtual_base_at);
  /// A sweep from a base at rest at @p X_virtual_base. @throws as above.
  LidarRender RenderLidar(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base);

  /// RGB, depth and instance mask from @p X_virtual_base.
  /// @throws std::logic_error if the camera is disabled in the config.
  CameraRender RenderCamera(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base);

  /// The static map (sampled on first call with the agents hidden, then cached).
  const StaticMap& StaticMapCloud();

  const world::World& twin() const;
  const scenario::Scenario& scenario() const;
  const VirtualWorldConfig& config() const;
  /// Instance id of the first agent (agents count up from it; static objects are below).
  world::InstanceId first_agent_instance() const;
  /// The scenario's agents as the runner holds them (for evaluation, e.g. an EpisodeMonitor).
  const scenario::ScenarioRunner& runner() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::virtual_world
