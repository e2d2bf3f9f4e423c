#include "svr/scenario/scenario_runner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace svr::scenario {
namespace {

// Agents that obey lights plan to stop this far before the stop line (front bumper), m.
constexpr double kStopLineMarginM = 0.05;
// Comfortable braking of a scripted agent approaching a red light, m/s^2.
constexpr double kLightBrakingMps2 = 1.0;
// Below this displacement per step the heading is kept rather than re-estimated, m.
constexpr double kMinHeadingDisplacementM = 1e-6;

// Lateral blend of a lane change: zero slope at both ends, so the heading has no kink.
double SmoothStep(double alpha) {
  alpha = std::clamp(alpha, 0.0, 1.0);
  return alpha * alpha * (3.0 - 2.0 * alpha);
}

vehicle::Footprint RectangleFootprint(const Eigen::Vector2d& center, double yaw, double length, double width) {
  vehicle::Footprint footprint;
  footprint.center = center;
  footprint.yaw = yaw;
  footprint.half_length = length / 2;
  footprint.half_width = width / 2;
  return footprint;
}

}  // namespace

world::InstanceId FirstAgentInstance(const world::World& world) {
  constexpr std::uint32_t kLastInstance = 0xFFFF;  // instance masks are 16-bit images
  for (std::uint32_t id = 1; id < kLastInstance; ++id) {
    if (world.ObjectIdOf(static_cast<world::InstanceId>(id)).empty()) return static_cast<world::InstanceId>(id);
  }
  throw std::invalid_argument("world '" + world.name + "' uses every instance id below " + std::to_string(kLastInstance));
}

struct ScenarioRunner::AgentRuntime {
  const AgentSpec* spec = nullptr;
  world::InstanceId instance = world::kNoInstance;
  // Lane following.
  const world::Road* road = nullptr;
  int lane = 0;
  std::optional<world::LanePath> path;
  double s = 0;
  // A lane change in progress.
  std::optional<world::LanePath> target_path;
  int target_lane = 0;
  double target_s = 0;
  double change_start_s = 0;
  double change_duration_s = 0;
  // Stop lines with a light on this agent's road: (s along the path, light).
  std::vector<std::pair<double, const world::TrafficLight*>> light_stops;
  // Speed control.
  double speed = 0;
  double target_speed = 0;
  double accel = 1.0;
  // Events.
  std::map<std::string, double> fired_at;
  double previous_ego_distance = std::numeric_limits<double>::infinity();
  double ttc = std::numeric_limits<double>::infinity();
  // Output.
  world::Pose2 pose;
  vehicle::Footprint footprint;
  bool finished = false;  // reached the end of an open path
};

ScenarioRunner::ScenarioRunner(Scenario scenario, const world::World& world, const vehicle::VehicleParams& ego_params,
                               world::InstanceId first_instance)
    : scenario_(std::move(scenario)), world_(world), ego_params_(ego_params) {
  agents_.resize(scenario_.agents.size());
  for (std::size_t i = 0; i < scenario_.agents.size(); ++i) {
    const AgentSpec& spec = scenario_.agents[i];
    AgentRuntime& agent = agents_[i];
    agent.spec = &spec;
    agent.instance = static_cast<world::InstanceId>(first_instance + i);
    agent.speed = spec.speed_mps;
    agent.target_speed = spec.speed_mps;
    if (spec.start) {
      agent.road = world_.FindRoad(spec.start->lane.road);
      if (agent.road == nullptr) throw std::invalid_argument("agent " + spec.id + ": no road " + spec.start->lane.road);
      agent.lane = spec.start->lane.lane;
      agent.path = world::LaneTravelPath(*agent.road, agent.lane);
      agent.s = spec.start->s_m;
      for (const world::TrafficLight& light : world_.traffic_lights) {
        for (const world::StopLine& stop : world_.stop_lines) {
          if (stop.id != light.stop_line || stop.road != agent.road->id) continue;
          if (!stop.lanes.empty() && std::find(stop.lanes.begin(), stop.lanes.end(), agent.lane) == stop.lanes.end()) continue;
          const world::StopLineSegment segment = world::StopLineGeometry(*agent.road, stop);
          agent.light_stops.emplace_back(agent.path->Project((segment.left_W + segment.right_W) / 2).s_m, &light);
        }
      }
    } else {
      agent.path = world::LanePath(spec.waypoints, spec.loop);
    }
    UpdateState(agent);
  }
  states_.resize(agents_.size());
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentRuntime& agent = agents_[i];
    states_[i] = {agent.spec->id, agent.instance, agent.spec->kind, agent.spec->size, agent.pose, agent.speed,
                  agent.footprint};
    states_[i].physical = agent.spec->physical;
  }
  for (const world::Box& box : world_.boxes) {
    static_footprints_.push_back(
        RectangleFootprint({box.pose.x, box.pose.y}, box.pose.yaw, box.size.x(), box.size.y()));
    static_ids_.push_back(box.id);
  }
  for (const world::Cylinder& cylinder : world_.cylinders) {
    static_footprints_.push_back(RectangleFootprint(cylinder.center, 0, 2 * cylinder.radius_m, 2 * cylinder.radius_m));
    static_ids_.push_back(cylinder.id);
  }
  for (const world::Wall& wall : world_.walls) {
    const std::size_t n = wall.polyline.size();
    for (std::size_t k = 0; k + 1 < n + (wall.closed ? 1 : 0); ++k) {
      const Eigen::Vector2d a = wall.polyline[k];
      const Eigen::Vector2d b = wall.polyline[(k + 1) % n];
      const Eigen::Vector2d d = b - a;
      static_footprints_.push_back(
          RectangleFootprint((a + b) / 2, std::atan2(d.y(), d.x()), d.norm(), wall.thickness_m));
      static_ids_.push_back(wall.id);
    }
  }
}

ScenarioRunner::~ScenarioRunner() = default;
ScenarioRunner::ScenarioRunner(Scenario scenario, const world::World& world, const vehicle::VehicleParams& ego_params)
    : ScenarioRunner(std::move(scenario), world, ego_params, FirstAgentInstance(world)) {}

ScenarioRunner::ScenarioRunner(ScenarioRunner&&) noexcept = default;

vehicle::VehicleState ScenarioRunner::InitialEgoState(const Scenario& scenario, const world::World& world,
                                                      const vehicle::VehicleParams& params) {
  (void)params;
  const world::Road* road = world.FindRoad(scenario.ego.start.lane.road);
  if (road == nullptr) throw std::invalid_argument("ego start: no road " + scenario.ego.start.lane.road);
  const world::LanePath path = world::LaneTravelPath(*road, scenario.ego.start.lane.lane);
  vehicle::VehicleState state;
  const Eigen::Vector2d p = path.PointAt(scenario.ego.start.s_m);
  state.x = p.x();
  state.y = p.y();
  state.yaw = path.HeadingAt(scenario.ego.start.s_m);
  state.speed = scenario.ego.speed_mps;
  return state;
}

world::LightState ScenarioRunner::LightStateOf(const std::string& id) const {
  for (const world::TrafficLight& light : world_.traffic_lights) {
    if (light.id == id) return light.StateAt(time_s_);
  }
  throw std::out_of_range("no traffic light '" + id + "'");
}

bool ScenarioRunner::TriggerHolds(const AgentRuntime& agent, const Trigger& trigger,
                                  const vehicle::VehicleState& ego) const {
  switch (trigger.kind) {
    case Trigger::Kind::kTime:
      return time_s_ >= trigger.value;
    case Trigger::Kind::kEgoDistanceBelow:
      return (agent.footprint.center - Eigen::Vector2d(ego.x, ego.y)).norm() < trigger.value;
    case Trigger::Kind::kTimeToCollisionBelow:
      return agent.ttc < trigger.value;
    case Trigger::Kind::kAheadOfEgo: {
      const vehicle::Footprint ego_footprint = vehicle::FootprintOf(ego, ego_params_);
      const double ego_s = agent.path->Project(ego_footprint.center).s_m;
      const double agent_s = agent.path->Project(agent.footprint.center).s_m;
      double lead = agent_s - ego_s;
      if (agent.path->closed()) {  // the shorter way round a loop
        const double length = agent.path->Length();
        lead = std::remainder(lead, length);
      }
      return lead >= trigger.value;
    }
    case Trigger::Kind::kLightState:
      return LightStateOf(trigger.light) == trigger.state;
    case Trigger::Kind::kAfterEvent: {
      auto fired = agent.fired_at.find(trigger.event);
      return fired != agent.fired_at.end() && time_s_ - fired->second >= trigger.value;
    }
  }
  return false;
}

void ScenarioRunner::UpdateState(AgentRuntime& agent) {
  const Eigen::Vector2d position = agent.path->PointAt(agent.s);
  const double heading = agent.path->HeadingAt(agent.s);
  agent.pose = {position.x(), position.y(), heading};
  agent.footprint = RectangleFootprint(position, heading, agent.spec->size.x(), agent.spec->size.y());
}

void ScenarioRunner::StepAgent(AgentRuntime& agent, double dt, const vehicle::VehicleState& ego) {
  // Events first: a trigger that holds now changes this step's motion.
  for (const Event& event : agent.spec->events) {
    if (agent.fired_at.count(event.id) != 0 || !TriggerHolds(agent, event.when, ego)) continue;
    agent.fired_at[event.id] = time_s_;
    fired_.push_back(agent.spec->id + "/" + event.id);
    switch (event.action.kind) {
      case Action::Kind::kSetSpeed:
        agent.target_speed = event.action.speed_mps;
        agent.accel = event.action.accel_mps2;
        break;
      case Action::Kind::kStop:
        agent.target_speed = 0;
        agent.accel = event.action.accel_mps2;
        break;
      case Action::Kind::kChangeLane:
        if (agent.road == nullptr || event.action.lane == agent.lane) break;
        agent.target_lane = event.action.lane;
        agent.target_path = world::LaneTravelPath(*agent.road, agent.target_lane);
        agent.target_s = agent.target_path->Project(agent.path->PointAt(agent.s)).s_m;
        agent.change_start_s = time_s_;
        agent.change_duration_s = event.action.duration_s;
        break;
    }
  }

  // Speed: towards the target at the commanded rate, capped to stop before a red light.
  double target = agent.target_speed;
  if (agent.spec->obeys_lights) {
    const double front_s = agent.s + agent.spec->size.x() / 2;
    for (const auto& [stop_s, light] : agent.light_stops) {
      const double gap = stop_s - kStopLineMarginM - front_s;
      if (gap < -kStopLineMarginM || light->StateAt(time_s_) == world::LightState::kGreen) continue;
      target = std::min(target, std::sqrt(2.0 * kLightBrakingMps2 * std::max(0.0, gap)));
    }
  }
  const double rate = target < agent.speed && target < agent.target_speed ? std::max(agent.accel, kLightBrakingMps2)
                                                                         : agent.accel;
  if (agent.speed < target) {
    agent.speed = std::min(target, agent.speed + rate * dt);
  } else {
    agent.speed = std::max(target, agent.speed - rate * dt);
  }

  // Position along the path (and the target lane's path during a change).
  const double advance = agent.speed * dt;
  const double length = agent.path->Length();
  agent.s += advance;
  if (!agent.path->closed() && agent.s >= length) {
    agent.s = length;
    agent.speed = 0;
    agent.finished = true;
  }
  Eigen::Vector2d position = agent.path->PointAt(agent.s);
  if (agent.target_path) {
    agent.target_s += advance;
    if (!agent.target_path->closed()) agent.target_s = std::min(agent.target_s, agent.target_path->Length());
    const double alpha = SmoothStep((time_s_ + dt - agent.change_start_s) / agent.change_duration_s);
    position = (1 - alpha) * position + alpha * agent.target_path->PointAt(agent.target_s);
    if (alpha >= 1.0) {
      agent.path = agent.target_path;
      agent.lane = agent.target_lane;
      agent.s = agent.target_s;
      agent.target_path.reset();
    }
  }
  const Eigen::Vector2d previous(agent.pose.x, agent.pose.y);
  double heading = agent.pose.yaw;
  if ((position - previous).norm() > kMinHeadingDisplacementM) {
    heading = std::atan2(position.y() - previous.y(), position.x() - previous.x());
  }
  agent.pose = {position.x(), position.y(), heading};
  agent.footprint = RectangleFootprint(position, heading, agent.spec->size.x(), agent.spec->size.y());

  // Time to collision with the ego from the rate of change of their distance.
  const double distance = vehicle::Distance(agent.footprint, vehicle::FootprintOf(ego, ego_params_));
  const double closing = (agent.previous_ego_distance - distance) / dt;
  const bool first_step = std::isinf(agent.previous_ego_distance);
  agent.ttc = !first_step && closing > 0 ? distance / closing : std::numeric_limits<double>::infinity();
  agent.previous_ego_distance = distance;
}

void ScenarioRunner::CheckCollisions(const vehicle::VehicleState& ego) {
  auto record = [&](const std::string& first, const std::string& other, bool overlapping) {
    const std::string key = first + "|" + other;
    const bool was = touching_[key];
    if (overlapping && !was) collisions_.push_back({time_s_, first, other});
    touching_[key] = overlapping;
  };
  const vehicle::Footprint ego_footprint = vehicle::FootprintOf(ego, ego_params_);
  for (const AgentRuntime& agent : agents_) {
    record("ego", agent.spec->id, vehicle::Overlaps(ego_footprint, agent.footprint));
  }
  for (std::size_t i = 0; i < static_footprints_.size(); ++i) {
    record("ego", static_ids_[i], vehicle::Overlaps(ego_footprint, static_footprints_[i]));
  }
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    for (std::size_t j = i + 1; j < agents_.size(); ++j) {
      record(agents_[i].spec->id, agents_[j].spec->id, vehicle::Overlaps(agents_[i].footprint, agents_[j].footprint));
    }
  }
}

void ScenarioRunner::Step(double dt, const vehicle::VehicleState& ego) {
  if (!(dt > 0) || !std::isfinite(dt)) throw std::invalid_argument("ScenarioRunner::Step: dt must be > 0");
  for (AgentRuntime& agent : agents_) StepAgent(agent, dt, ego);
  time_s_ += dt;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    states_[i].pose = agents_[i].pose;
    states_[i].speed_mps = agents_[i].speed;
    states_[i].footprint = agents_[i].footprint;
    states_[i].ego_distance_m = agents_[i].previous_ego_distance;
    states_[i].time_to_collision_s = agents_[i].ttc;
  }
  CheckCollisions(ego);
}

}  // namespace svr::scenario
