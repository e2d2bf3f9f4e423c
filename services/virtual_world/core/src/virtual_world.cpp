#include "svr/virtual_world/virtual_world.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>

#include "svr/scenario/scenario_runner.h"
#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"
#include "svr/sim/scene.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace svr::virtual_world {
namespace {

sim::LidarConfig NoiseFree(sim::LidarConfig config) {
  config.range_noise_sigma_m = 0;
  config.dropout_probability = 0;
  return config;
}

Eigen::Isometry3d AgentGroundPose(const scenario::AgentState& agent) {
  Eigen::Isometry3d X = world::Pose2{agent.pose.x, agent.pose.y, agent.pose.yaw}.ToIsometry();
  X.translation().z() = 0;
  return X;
}

/// s until @p light changes state after scenario time @p t_s; +inf if all phases agree.
double TimeToChange(const world::TrafficLight& light, double t_s) {
  double cycle = 0;
  for (const auto& phase : light.phases) cycle += phase.duration_s;
  if (light.phases.empty() || !(cycle > 0)) return std::numeric_limits<double>::infinity();
  const world::LightState now = light.StateAt(t_s);
  bool any_other = false;
  for (const auto& phase : light.phases) any_other = any_other || phase.state != now;
  if (!any_other) return std::numeric_limits<double>::infinity();
  double into = std::fmod(t_s + light.offset_s, cycle);
  if (into < 0) into += cycle;
  // Walk the phases from the current one (twice round covers a wrap) to the first of another state.
  std::size_t i = 0;
  double phase_end = light.phases[0].duration_s;
  while (i + 1 < light.phases.size() && into >= phase_end) {
    ++i;
    phase_end += light.phases[i].duration_s;
  }
  double remaining = phase_end - into;
  for (std::size_t k = 1; k <= 2 * light.phases.size(); ++k) {
    const auto& next = light.phases[(i + k) % light.phases.size()];
    if (next.state != now) return remaining;
    remaining += next.duration_s;
  }
  return std::numeric_limits<double>::infinity();
}

Eigen::Vector2d ContactPoint(const vehicle::Footprint& a, const vehicle::Footprint& b) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& corner : a.Corners()) {
    if (b.Contains(corner)) {
      sum += corner;
      ++n;
    }
  }
  for (const auto& corner : b.Corners()) {
    if (a.Contains(corner)) {
      sum += corner;
      ++n;
    }
  }
  return n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d((a.center + b.center) / 2);
}

}  // namespace

const char* ToString(ScenarioPhase phase) {
  switch (phase) {
    case ScenarioPhase::kWaitingForEgo: return "WAITING_FOR_EGO";
    case ScenarioPhase::kRunning: return "RUNNING";
    case ScenarioPhase::kFinished: return "FINISHED";
  }
  return "UNKNOWN";
}

struct VirtualWorld::Impl {
  Impl(world::World twin_in, scenario::Scenario scenario_in, const VirtualWorldConfig& config_in)
      : config(config_in),
        twin(std::move(twin_in)),
        scenario(std::move(scenario_in)),
        first_instance(scenario::FirstAgentInstance(twin)),
        runner(scenario, twin, config.ego, first_instance),
        scene(twin) {
    if (config.lidar_enabled) lidar.emplace(NoiseFree(config.lidar));
    if (config.camera_enabled) camera.emplace(config.VirtualCamera());
    for (std::size_t i = 0; i < runner.agents().size(); ++i) {
      const auto& agent = runner.agents()[i];
      // A physical agent is in the physical world (the real sensors see it): the twin does not
      // render it; it stays in the obstacle list for privileged drivers.
      if (agent.physical) continue;
      handles.push_back(scene.AddAgent(scenario::AppearanceOf(scenario.agents[i], twin), agent.instance));
      rendered_agents.push_back(i);
    }
    for (const world::TrafficLight& light : twin.traffic_lights) {
      TrafficLightStatus status;
      status.id = light.id;
      status.stop_line = light.stop_line;
      const world::StopLine* stop_line = twin.FindStopLine(light.stop_line);
      const world::Road* road = stop_line != nullptr ? twin.FindRoad(stop_line->road) : nullptr;
      if (road != nullptr) {
        const world::StopLineSegment segment = world::StopLineGeometry(*road, *stop_line);
        status.stop_line_right_virtual = segment.right_W;
        status.stop_line_left_virtual = segment.left_W;
      }
      lights.push_back(status);
    }
    this->status.duration_s = scenario.duration_s;
    UpdateObstacles(0);
    PoseAgents();
  }

  void UpdateObstacles(double dt) {
    const auto& agents = runner.agents();
    obstacles.resize(agents.size());
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const scenario::AgentState& agent = agents[i];
      Obstacle& o = obstacles[i];
      const Eigen::Vector3d previous = o.X_virtual_obstacle.translation();
      o.id = agent.id;
      o.instance = agent.instance;
      o.kind = agent.kind;
      o.size = agent.size;
      o.X_virtual_obstacle = AgentGroundPose(agent);
      o.X_virtual_obstacle.translation().z() = agent.size.z() / 2;
      o.speed_mps = agent.speed_mps;
      o.ego_distance_m = agent.ego_distance_m;
      o.time_to_collision_s = agent.time_to_collision_s;
      if (dt > 0) {
        o.velocity_virtual = (o.X_virtual_obstacle.translation() - previous) / dt;
      } else {
        o.velocity_virtual = agent.speed_mps * Eigen::Vector3d(std::cos(agent.pose.yaw), std::sin(agent.pose.yaw), 0);
      }
    }
  }

  void PoseAgents() {
    std::vector<std::pair<sim::AgentHandle, Eigen::Isometry3d>> poses;
    for (std::size_t i = 0; i < handles.size(); ++i) {
      poses.emplace_back(handles[i], AgentGroundPose(runner.agents()[rendered_agents[i]]));
    }
    if (!poses.empty()) scene.SetAgentPoses(poses);
    scene.SetTime(runner.time_s());
  }

  vehicle::VehicleState EgoState(const PoseSample& pose) const {
    vehicle::VehicleState state;
    state.x = pose.p_virtual_base.x();
    state.y = pose.p_virtual_base.y();
    state.yaw = pose.Yaw();
    state.speed = pose.v_virtual_base.dot(pose.q_virtual_base.normalized() * Eigen::Vector3d::UnitX());
    state.t = runner.time_s();
    return state;
  }

  CollisionEvent MakeCollision(const scenario::Collision& c, std::int64_t t_ns, const vehicle::VehicleState& ego) {
    CollisionEvent event;
    event.t_ns = t_ns;
    event.time_s = c.time_s;
    event.other = c.other;
    const vehicle::Footprint ego_footprint = vehicle::FootprintOf(ego, config.ego);
    const auto& agents = runner.agents();
    const auto it = std::find_if(agents.begin(), agents.end(), [&](const auto& a) { return a.id == c.other; });
    if (it == agents.end()) {
      event.other_is_agent = false;
      event.position_virtual = ego_footprint.center;
      return event;
    }
    const auto index = static_cast<std::size_t>(it - agents.begin());
    event.position_virtual = ContactPoint(ego_footprint, it->footprint);
    for (const auto& [time_s, ttcs] : ttc_history) {
      if (time_s >= c.time_s - kTtcWindowS && time_s < c.time_s) {
        event.min_ttc_before_s = std::min(event.min_ttc_before_s, ttcs[index]);
      }
    }
    return event;
  }

  VirtualWorldConfig config;
  world::World twin;  // the runner keeps a reference: Impl lives on the heap and never moves
  scenario::Scenario scenario;
  world::InstanceId first_instance;
  scenario::ScenarioRunner runner;
  sim::Scene scene;
  std::vector<sim::AgentHandle> handles;
  std::vector<std::size_t> rendered_agents;  // per handle: its index in runner.agents() (virtual agents)
  std::optional<sim::LidarModel> lidar;
  std::optional<sim::CameraModel> camera;
  std::uint64_t camera_frames = 0;
  std::vector<Obstacle> obstacles;
  std::vector<TrafficLightStatus> lights;  // geometry fixed, state filled on request
  ScenarioStatus status;
  bool has_time = false;
  std::int64_t last_t_ns = 0;
  std::optional<vehicle::VehicleState> last_ego;
  std::size_t fired_seen = 0;
  std::size_t collisions_seen = 0;
  std::deque<std::pair<double, std::vector<double>>> ttc_history;  // (scenario time, TTC per agent)
  std::optional<StaticMap> static_map;
};

VirtualWorld::VirtualWorld(const VirtualWorldConfig& config) {
  config.Validate();
  const auto [world_path, physical_path] = scenario::ScenarioWorldPaths(config.scenario_path);
  (void)physical_path;  // the twin only: the physical stand-in is the sensor gateway's
  world::World twin = world::LoadWorld(world_path);
  scenario::Scenario scenario = scenario::LoadScenario(config.scenario_path, twin);
  impl_ = std::make_unique<Impl>(std::move(twin), std::move(scenario), config);
}

VirtualWorld::VirtualWorld(world::World twin, scenario::Scenario scenario, const VirtualWorldConfig& config) {
  config.Validate();
  impl_ = std::make_unique<Impl>(std::move(twin), std::move(scenario), config);
}

VirtualWorld::~VirtualWorld() = default;
VirtualWorld::VirtualWorld(VirtualWorld&&) noexcept = default;
VirtualWorld& VirtualWorld::operator=(VirtualWorld&&) noexcept = default;

StepResult VirtualWorld::Step(std::int64_t t_ns, const std::optional<PoseSample>& ego) {
  Impl& m = *impl_;
  if (m.has_time && t_ns <= m.last_t_ns) {
    throw std::invalid_argument("VirtualWorld::Step: time " + std::to_string(t_ns) +
                                " ns is not after the previous tick's " + std::to_string(m.last_t_ns) + " ns");
  }
  if (ego && (!ego->p_virtual_base.allFinite() || !ego->q_virtual_base.coeffs().allFinite() ||
              !ego->v_virtual_base.allFinite() || !(ego->q_virtual_base.norm() > 0))) {
    throw std::invalid_argument("VirtualWorld::Step: the ego pose at " + std::to_string(ego->t_ns) +
                                " ns has a non-finite field or a zero quaternion");
  }
  StepResult result;
  // A tick before the first ego pose changes nothing, not even the clock: the first pose may
  // then start the scenario at that same time (a simulator holding its clock until every
  // process is ready ticks everyone once at the held time).
  if (m.status.phase == ScenarioPhase::kWaitingForEgo && !ego) {
    result.phase = m.status.phase;
    return result;
  }
  const std::int64_t previous_t_ns = m.last_t_ns;
  m.has_time = true;
  m.last_t_ns = t_ns;

  if (m.status.phase == ScenarioPhase::kWaitingForEgo) {
    m.status.phase = ScenarioPhase::kRunning;
    m.status.start_t_ns = t_ns;
    m.last_ego = m.EgoState(*ego);
    result.phase = m.status.phase;
    return result;
  }
  if (m.status.phase == ScenarioPhase::kFinished) {
    result.phase = m.status.phase;
    return result;
  }

  const double dt = static_cast<double>(t_ns - previous_t_ns) * 1e-9;
  vehicle::VehicleState state;
  if (ego) {
    state = m.EgoState(*ego);
  } else {
    state = *m.last_ego;
    result.held_ego_pose = true;
  }
  state.t = m.runner.time_s() + dt;
  m.runner.Step(dt, state);
  m.last_ego = state;
  const double now_s = m.runner.time_s();

  const auto& fired = m.runner.fired_events();
  for (; m.fired_seen < fired.size(); ++m.fired_seen) {
    const FiredEvent event{fired[m.fired_seen], now_s};
    m.status.fired_events.push_back(event);
    result.new_events.push_back(event);
  }
  while (!m.ttc_history.empty() && m.ttc_history.front().first < now_s - kTtcWindowS) m.ttc_history.pop_front();
  const auto& collisions = m.runner.collisions();
  for (; m.collisions_seen < collisions.size(); ++m.collisions_seen) {
    const scenario::Collision& c = collisions[m.collisions_seen];
    if (c.first != "ego") continue;  // agent-agent contacts are the scenario's business
    const CollisionEvent event = m.MakeCollision(c, t_ns, state);
    m.status.collisions.push_back(event);
    result.new_collisions.push_back(event);
  }
  std::vector<double> ttcs;
  for (const auto& agent : m.runner.agents()) ttcs.push_back(agent.time_to_collision_s);
  m.ttc_history.emplace_back(now_s, std::move(ttcs));

  m.UpdateObstacles(dt);
  m.PoseAgents();
  m.status.time_s = now_s;
  if (m.runner.finished()) m.status.phase = ScenarioPhase::kFinished;
  result.phase = m.status.phase;
  return result;
}

const std::vector<Obstacle>& VirtualWorld::obstacles() const { return impl_->obstacles; }

std::vector<TrafficLightStatus> VirtualWorld::TrafficLights() const {
  std::vector<TrafficLightStatus> lights = impl_->lights;
  const double t = impl_->runner.time_s();
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const world::TrafficLight& light = impl_->twin.traffic_lights[i];
    lights[i].state = light.StateAt(t);
    lights[i].time_to_change_s = TimeToChange(light, t);
  }
  return lights;
}

const ScenarioStatus& VirtualWorld::status() const { return impl_->status; }

LidarRender VirtualWorld::RenderLidar(std::int64_t t_ns, const PoseAtNs& X_virtual_base_at) {
  Impl& m = *impl_;
  if (!m.lidar) throw std::logic_error("VirtualWorld::RenderLidar: the lidar is disabled in the configuration");
  // The scan runs on a clock relative to t_ns, so column times keep nanosecond resolution
  // whatever the epoch of t_ns (a double of seconds since 1970 resolves only ~0.2 us).
  sim::LidarScanResult scan = m.lidar->Scan(
      m.scene,
      [&](double t_rel_s) { return X_virtual_base_at(t_ns + static_cast<std::int64_t>(std::llround(t_rel_s * 1e9))); },
      0.0);
  LidarRender render;
  render.stamp_ns = t_ns;
  render.X_virtual_lidar = scan.X_world_lidar;
  render.X_virtual_base = scan.X_world_lidar * m.lidar->config().X_base_lidar.inverse();
  render.points = std::move(scan.points);
  render.instances = std::move(scan.instances);
  return render;
}

LidarRender VirtualWorld::RenderLidar(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base) {
  return RenderLidar(t_ns, [&](std::int64_t) { return X_virtual_base; });
}

CameraRender VirtualWorld::RenderCamera(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base) {
  Impl& m = *impl_;
  if (!m.camera) throw std::logic_error("VirtualWorld::RenderCamera: the camera is disabled in the configuration");
  sim::CameraFrame frame = m.camera->Render(m.scene, X_virtual_base, m.camera_frames++);
  CameraRender render;
  render.stamp_ns = t_ns;
  render.X_virtual_base = X_virtual_base;
  render.X_virtual_camera = X_virtual_base * m.camera->config().X_base_camera;
  render.rgb = std::move(frame.rgb);
  render.depth = std::move(frame.depth);
  render.instances = std::move(frame.instances);
  return render;
}

const StaticMap& VirtualWorld::StaticMapCloud() {
  Impl& m = *impl_;
  if (!m.static_map) {
    for (sim::AgentHandle h : m.handles) m.scene.SetAgentVisible(h, false);
    try {
      m.static_map = StaticMapSampler(m.config.static_map).Sample(m.twin, m.scene);
    } catch (...) {
      for (sim::AgentHandle h : m.handles) m.scene.SetAgentVisible(h, true);
      throw;
    }
    for (sim::AgentHandle h : m.handles) m.scene.SetAgentVisible(h, true);
  }
  return *m.static_map;
}

const world::World& VirtualWorld::twin() const { return impl_->twin; }
const scenario::Scenario& VirtualWorld::scenario() const { return impl_->scenario; }
const VirtualWorldConfig& VirtualWorld::config() const { return impl_->config; }
world::InstanceId VirtualWorld::first_agent_instance() const { return impl_->first_instance; }

const scenario::ScenarioRunner& VirtualWorld::runner() const { return impl_->runner; }

}  // namespace svr::virtual_world
