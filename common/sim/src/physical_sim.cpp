#include "svr/sim/physical_sim.h"

#include "svr/sim/robot_sensors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace svr::sim {
namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kMaxRateHz = 10000;  // beyond any sensor of a small robot; keeps periods >= 100 us
// A contact ends once the ego is this far clear of the obstacle, m: more than a blocked robot's
// creep between steps (under 0.1 mm), less than any deliberate backing off.
constexpr double kContactReleaseM = 0.01;

[[noreturn]] void ThrowField(const std::string& field, const std::string& rule, double value) {
  std::ostringstream os;
  os.precision(10);
  os << "PhysicalSimConfig." << field << " must be " << rule << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

void RequireRate(const std::string& field, double rate_hz, double lo) {
  if (!(std::isfinite(rate_hz) && rate_hz >= lo && rate_hz <= kMaxRateHz)) {
    ThrowField(field, "in [" + std::to_string(lo) + ", " + std::to_string(kMaxRateHz) + "] Hz", rate_hz);
  }
}

/// SplitMix64 of (seed, stream): independent-looking seeds for each sensor from one seed.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

const PhysicalSimConfig& Validated(const PhysicalSimConfig& config) {
  config.Validate();
  return config;
}

vehicle::Footprint Rectangle(const Eigen::Vector2d& center, double yaw, double length, double width) {
  vehicle::Footprint footprint;
  footprint.center = center;
  footprint.yaw = yaw;
  footprint.half_length = length / 2;
  footprint.half_width = width / 2;
  return footprint;
}

/// Every instance id the objects of @p world use.
std::vector<world::InstanceId> UsedInstances(const world::World& world) {
  std::vector<world::InstanceId> used{world.ground_instance};
  const auto add = [&](const auto& objects) {
    for (const auto& object : objects) used.push_back(object.instance);
  };
  add(world.roads);
  add(world.intersections);
  add(world.stop_lines);
  add(world.walls);
  add(world.boxes);
  add(world.cylinders);
  add(world.meshes);
  add(world.traffic_lights);
  return used;
}

double WallSecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

sim::LidarConfig PhysicalSimConfig::DefaultLidar() { return sim::RobotLidar(); }

sim::CameraConfig PhysicalSimConfig::DefaultCamera() { return sim::RobotCamera(); }

void ApplyNoise(std::uint64_t seed, NoisePreset noise, PhysicalSimConfig& sim) {
  if (noise == NoisePreset::kIdeal) {
    sim.imu_model.noise = vehicle::ImuNoise::Ideal();
    sim.lidar.range_noise_sigma_m = 0;
    sim.lidar.dropout_probability = 0;
    sim.wheel_odometry_model.speed_slip_std = 0;
    sim.wheel_odometry_model.speed_noise_std_m_s = 0;
    sim.wheel_odometry_model.yaw_rate_slip_std = 0;
    sim.wheel_odometry_model.yaw_rate_noise_std_rad_s = 0;
  } else {
    sim.imu_model.noise = vehicle::ImuNoise::ConsumerMems();
    sim.wheel_odometry_model = vehicle::WheelOdometryConfig{};
  }
  sim.imu_model.noise.seed = DeriveSeed(seed, 0);
  sim.lidar.seed = DeriveSeed(seed, 1);
  sim.camera_model.seed = DeriveSeed(seed, 2);
  sim.wheel_odometry_model.seed = DeriveSeed(seed, 3);
}

void PhysicalSimConfig::Validate() const {
  RequireRate("physics_rate_hz", physics_rate_hz, 10);
  if (!(std::isfinite(base_height_m) && base_height_m >= 0)) ThrowField("base_height_m", "finite and >= 0", base_height_m);
  // Rates are checked even for disabled streams: enabling one later must not need a re-check.
  RequireRate("imu.rate_hz", imu.rate_hz, 1e-3);
  RequireRate("lidar.rate_hz", lidar.rate_hz, 1e-3);
  RequireRate("camera.rate_hz", camera.rate_hz, 1e-3);
  RequireRate("wheel_odometry.rate_hz", wheel_odometry.rate_hz, 1e-3);
  RequireRate("ground_truth.rate_hz", ground_truth.rate_hz, 1e-3);
  RequireRate("clock.rate_hz", clock.rate_hz, 1e-3);
  imu_model.Validate();
  lidar.Validate();
  camera_model.Validate();
  wheel_odometry_model.Validate();
}

PhysicalSim::PhysicalSim(const world::World& physical_world, const vehicle::VehicleParams& params,
                         const vehicle::VehicleState& initial_state, const PhysicalSimConfig& config)
    : config_(Validated(config)),
      model_(params),
      scene_(std::make_unique<sim::Scene>(physical_world)),
      X_physical_virtual_(physical_world.X_physical_virtual),
      imu_(config.imu_model),
      lidar_(config.lidar),
      camera_(config.camera_model),
      odometry_(config.wheel_odometry_model, params.wheelbase_m),
      step_ns_(SecondsToNs(1.0 / config.physics_rate_hz)),
      now_ns_(config.start_ns),
      state_time_ns_(config.start_ns),
      state_(initial_state) {
  for (const auto& [field, value] : {std::pair{"x", initial_state.x}, {"y", initial_state.y},
                                     {"yaw", initial_state.yaw}, {"speed", initial_state.speed},
                                     {"steer", initial_state.steer}}) {
    if (!std::isfinite(value)) {
      throw std::invalid_argument(std::string("PhysicalSim: initial_state.") + field + " must be finite (got " +
                                  std::to_string(value) + ")");
    }
  }
  state_.t = 0;
  state_.accel = 0;
  state_.steer_rate = 0;

  // The standing objects of "Physical obstacles", as ScenarioRunner's static footprints.
  const auto add_static = [&](const std::string& id, const vehicle::Footprint& footprint, double radius_m) {
    Obstacle obstacle;
    obstacle.id = id;
    obstacle.footprint = footprint;
    obstacle.radius_m = radius_m;
    obstacles_.push_back(obstacle);
  };
  for (const world::Wall& wall : physical_world.walls) {
    const std::size_t n = wall.polyline.size();
    for (std::size_t k = 0; k + 1 < n + (wall.closed ? 1 : 0); ++k) {
      const Eigen::Vector2d a = wall.polyline[k];
      const Eigen::Vector2d b = wall.polyline[(k + 1) % n];
      const Eigen::Vector2d d = b - a;
      add_static(wall.id, Rectangle((a + b) / 2, std::atan2(d.y(), d.x()), d.norm(), wall.thickness_m), -1);
    }
  }
  for (const world::Box& box : physical_world.boxes) {
    if (box.base_z_m >= params.height_m) continue;  // overhead: the robot passes beneath
    add_static(box.id, Rectangle({box.pose.x, box.pose.y}, box.pose.yaw, box.size.x(), box.size.y()), -1);
  }
  for (const world::Cylinder& cylinder : physical_world.cylinders) {
    add_static(cylinder.id, Rectangle(cylinder.center, 0, 2 * cylinder.radius_m, 2 * cylinder.radius_m),
               cylinder.radius_m);
  }
  const vehicle::Footprint ego = vehicle::FootprintOf(state_, model_.params());
  for (Obstacle& obstacle : obstacles_) obstacle.touching = Overlaps(obstacle, ego);  // no report at the start
  used_instances_ = UsedInstances(physical_world);
}

double PhysicalSim::Gap(const Obstacle& obstacle, const vehicle::Footprint& ego) const {
  if (obstacle.radius_m > 0) return std::max(0.0, vehicle::Distance(ego, obstacle.footprint.center) - obstacle.radius_m);
  return vehicle::Distance(ego, obstacle.footprint);
}

bool PhysicalSim::Overlaps(const Obstacle& obstacle, const vehicle::Footprint& ego) const {
  if (!obstacle.placed) return false;
  if (obstacle.radius_m > 0) return vehicle::Distance(ego, obstacle.footprint.center) <= obstacle.radius_m;
  return vehicle::Overlaps(ego, obstacle.footprint);
}

std::size_t PhysicalSim::AddAgent(const std::string& id, const world::AgentAppearance& appearance,
                                  world::InstanceId instance) {
  if (id.empty()) throw std::invalid_argument("PhysicalSim::AddAgent: the agent id is empty");
  for (const AgentSlot& slot : agents_) {
    if (obstacles_[slot.obstacle].id == id) {
      throw std::invalid_argument("PhysicalSim::AddAgent: agent '" + id + "' was added before");
    }
  }
  if (instance == world::kNoInstance ||
      std::find(used_instances_.begin(), used_instances_.end(), instance) != used_instances_.end()) {
    throw std::invalid_argument("PhysicalSim::AddAgent: agent '" + id + "': instance " + std::to_string(instance) +
                                " is 0 or used by the physical world or another agent");
  }
  const sim::AgentHandle handle = scene_->AddAgent(appearance, instance);
  Obstacle obstacle;
  obstacle.id = id;
  obstacle.agent = true;
  obstacle.placed = false;
  obstacles_.push_back(obstacle);
  agents_.push_back({obstacles_.size() - 1, handle, appearance.size});
  used_instances_.push_back(instance);
  return agents_.size() - 1;
}

void PhysicalSim::SetAgentPoses(const std::vector<world::Pose2>& X_physical_agent) {
  if (X_physical_agent.size() != agents_.size()) {
    throw std::invalid_argument("PhysicalSim::SetAgentPoses: " + std::to_string(X_physical_agent.size()) +
                                " poses for " + std::to_string(agents_.size()) + " agents");
  }
  std::vector<std::pair<sim::AgentHandle, Eigen::Isometry3d>> poses;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const world::Pose2& pose = X_physical_agent[i];
    Obstacle& obstacle = obstacles_[agents_[i].obstacle];
    if (!(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw))) {
      throw std::invalid_argument("PhysicalSim::SetAgentPoses: the pose of agent '" + obstacle.id +
                                  "' is not finite");
    }
    obstacle.footprint = Rectangle({pose.x, pose.y}, pose.yaw, agents_[i].size.x(), agents_[i].size.y());
    obstacle.placed = true;
    poses.emplace_back(agents_[i].handle, pose.ToIsometry());  // Pose2 puts the agent's frame on the ground
  }
  if (!poses.empty()) scene_->SetAgentPoses(poses);
}

vehicle::VehicleState PhysicalSim::ResolveContacts(vehicle::VehicleState next) {
  const vehicle::Footprint before = vehicle::FootprintOf(state_, model_.params());
  const vehicle::Footprint after = vehicle::FootprintOf(next, model_.params());
  // Blocked if the ego's own motion made an overlap (it did not overlap from where it started).
  bool blocked = false;
  std::vector<bool> reached(obstacles_.size());
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    reached[k] = Overlaps(obstacles_[k], after);
    if (reached[k] && config_.stop_on_contact && !Overlaps(obstacles_[k], before)) blocked = true;
  }
  const vehicle::Footprint& final_footprint = blocked ? before : after;
  // Ids, not obstacles: a wall is several segments, and sliding from one to the next of the
  // same wall is the same contact.
  std::vector<std::string> was_touching;
  for (const Obstacle& obstacle : obstacles_) {
    if (obstacle.touching) was_touching.push_back(obstacle.id);
  }
  std::vector<std::size_t> met;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    Obstacle& obstacle = obstacles_[k];
    // A robot pressing against an obstacle creeps back and forth by less than a millimetre
    // between blocked steps: the contact lasts until it is kContactReleaseM clear.
    obstacle.touching = reached[k] || (obstacle.touching && Gap(obstacle, final_footprint) <= kContactReleaseM);
    if (!obstacle.touching) continue;
    const std::string& id = obstacle.id;
    const auto same_id = [&](std::size_t j) { return obstacles_[j].id == id; };
    if (std::find(was_touching.begin(), was_touching.end(), id) == was_touching.end() &&
        std::none_of(met.begin(), met.end(), same_id)) {
      met.push_back(k);
    }
  }
  const double speed_before = state_.speed;
  if (blocked) {
    next.x = state_.x;
    next.y = state_.y;
    next.yaw = state_.yaw;
    next.speed = 0;
    next.accel = 0;
    ++stats_.blocked_steps;
  }
  for (const std::size_t k : met) {
    ContactEvent contact;
    contact.stamp_ns = state_time_ns_ + step_ns_;
    contact.time_s = ScenarioSeconds(contact.stamp_ns);
    contact.other = obstacles_[k].id;
    contact.with_agent = obstacles_[k].agent;
    contact.ego_speed_mps = speed_before;
    contact.stopped = blocked;
    contact.p_physical_base = Eigen::Vector2d(next.x, next.y);
    contacts_.push_back(contact);
    ++stats_.contacts;
  }
  return next;
}

PhysicalSim::~PhysicalSim() = default;

void PhysicalSim::SetCommand(const vehicle::ActuatorCommand& command) {
  for (const auto& [field, value] :
       {std::pair{"steer", command.steer}, {"throttle", command.throttle}, {"brake", command.brake}}) {
    if (!std::isfinite(value)) {
      throw std::invalid_argument(std::string("PhysicalSim::SetCommand: ") + field + " must be finite (got " +
                                  std::to_string(value) + ")");
    }
  }
  command_ = command;
}

double PhysicalSim::ScenarioSeconds(Nanoseconds t_ns) const { return NsToSeconds(t_ns - config_.start_ns); }

Nanoseconds PhysicalSim::next_physics_ns() const { return latched_ ? state_time_ns_ + step_ns_ : state_time_ns_; }

bool PhysicalSim::Enabled(Stream stream) const {
  switch (stream) {
    case Stream::kGroundTruth: return config_.ground_truth.enabled;
    case Stream::kImu: return config_.imu.enabled;
    case Stream::kWheelOdometry: return config_.wheel_odometry.enabled;
    case Stream::kLidar: return config_.lidar_enabled;
    case Stream::kCamera: return config_.camera.enabled;
    case Stream::kClock: return config_.clock.enabled;
    case Stream::kCount: break;
  }
  return false;
}

double PhysicalSim::RateHz(Stream stream) const {
  switch (stream) {
    case Stream::kGroundTruth: return config_.ground_truth.rate_hz;
    case Stream::kImu: return config_.imu.rate_hz;
    case Stream::kWheelOdometry: return config_.wheel_odometry.rate_hz;
    case Stream::kLidar: return config_.lidar.rate_hz;
    case Stream::kCamera: return config_.camera.rate_hz;
    case Stream::kClock: return config_.clock.rate_hz;
    case Stream::kCount: break;
  }
  return 1;
}

Nanoseconds PhysicalSim::SampleTime(Stream stream, std::uint64_t k) const {
  // From k, not by adding periods: no drift, and 1e9 / rate need not be whole nanoseconds.
  // Exact while k * 1e9 / rate < 2^53 ns (104 days).
  return config_.start_ns + static_cast<Nanoseconds>(std::llround(static_cast<double>(k) * 1e9 / RateHz(stream)));
}

Nanoseconds PhysicalSim::DeliveryTime(Stream stream) const {
  const std::uint64_t k = next_index_[static_cast<int>(stream)];
  // A scan is delivered when its sweep ends, which is when the next one starts.
  return stream == Stream::kLidar ? SampleTime(stream, k + 1) : SampleTime(stream, k);
}

void PhysicalSim::ProcessPhysicsBoundary() {
  if (latched_) {
    history_.push_back({state_time_ns_, state_, step_command_});
    state_ = ResolveContacts(model_.Step(state_, step_command_, NsToSeconds(step_ns_)));
    state_time_ns_ += step_ns_;
    state_.t = ScenarioSeconds(state_time_ns_);  // exact, not a running sum of steps
    ++stats_.physics_steps;
    // Keep one lidar sweep and a step of margin; older steps are never asked for again.
    const Nanoseconds keep_ns = SecondsToNs(1.0 / config_.lidar.rate_hz) + 2 * step_ns_;
    while (!history_.empty() && history_.front().t_ns + keep_ns < state_time_ns_) history_.pop_front();
  }
  step_command_ = command_;
  latched_ = true;
}

vehicle::VehicleState PhysicalSim::StateAt(Nanoseconds t_ns) const {
  // Precondition (internal): t_ns in [oldest record, state_time_ + step) and the current step
  // is latched, which the event loop guarantees (physics boundaries are processed first).
  const vehicle::VehicleState* base = &state_;
  Nanoseconds base_ns = state_time_ns_;
  const vehicle::ActuatorCommand* command = &step_command_;
  if (t_ns < state_time_ns_) {
    auto it = std::upper_bound(history_.begin(), history_.end(), t_ns,
                               [](Nanoseconds t, const StepRecord& r) { return t < r.t_ns; });
    if (it == history_.begin()) {
      throw std::logic_error("PhysicalSim::StateAt: time " + std::to_string(t_ns) + " ns is before the kept history");
    }
    --it;
    base = &it->state;
    base_ns = it->t_ns;
    command = &it->command;
  }
  if (t_ns == base_ns) return *base;
  vehicle::VehicleState state = model_.Step(*base, *command, NsToSeconds(t_ns - base_ns));
  state.t = ScenarioSeconds(t_ns);
  return state;
}

void PhysicalSim::Deliver(Stream stream, Nanoseconds t_ns, SimSink& sink) {
  const std::uint64_t k = next_index_[static_cast<int>(stream)]++;
  const double base_height = config_.base_height_m;
  switch (stream) {
    case Stream::kGroundTruth: {
      GroundTruthEvent event;
      event.stamp_ns = t_ns;
      event.state = StateAt(t_ns);
      event.X_physical_base = vehicle::Pose3(event.state, base_height);
      event.X_virtual_base = X_physical_virtual_.inverse() * event.X_physical_base;
      event.twist.linear_base = Eigen::Vector3d(event.state.speed, 0, 0);
      event.twist.angular_base = Eigen::Vector3d(0, 0, event.state.YawRate(model_.params().wheelbase_m));
      ++stats_.ground_truth;
      sink.OnGroundTruth(event);
      break;
    }
    case Stream::kImu: {
      ImuEvent event;
      event.stamp_ns = t_ns;
      const vehicle::VehicleState state = StateAt(t_ns);
      event.sample = imu_.Measure(vehicle::ToRigidBodyState(state, model_.params(), base_height),
                                  1.0 / config_.imu.rate_hz);
      ++stats_.imu;
      sink.OnImu(event);
      break;
    }
    case Stream::kWheelOdometry: {
      WheelOdometryEvent event;
      event.stamp_ns = t_ns;
      event.sample = odometry_.Measure(StateAt(t_ns));
      ++stats_.wheel_odometry;
      sink.OnWheelOdometry(event);
      break;
    }
    case Stream::kLidar: {
      LidarEvent event;
      event.stamp_ns = SampleTime(stream, k);
      event.end_ns = t_ns;
      const Nanoseconds start_ns = event.stamp_ns;
      const auto pose_at = [&](double t_s) {
        // Column times come back in scenario seconds; clamp the round trip into the sweep.
        Nanoseconds column_ns = config_.start_ns + SecondsToNs(t_s);
        column_ns = std::clamp(column_ns, start_ns, t_ns);
        return vehicle::Pose3(StateAt(column_ns), base_height);
      };
      scene_->SetTime(ScenarioSeconds(start_ns));
      const auto wall_start = std::chrono::steady_clock::now();
      event.scan = lidar_.Scan(*scene_, pose_at, ScenarioSeconds(start_ns));
      stats_.lidar_wall_s += WallSecondsSince(wall_start);
      ++stats_.lidar;
      sink.OnLidar(event);
      break;
    }
    case Stream::kCamera: {
      CameraEvent event;
      event.stamp_ns = t_ns;
      event.frame_index = k;
      const Eigen::Isometry3d X_physical_base = vehicle::Pose3(StateAt(t_ns), base_height);
      event.X_physical_camera = X_physical_base * config_.camera_model.X_base_camera;
      scene_->SetTime(ScenarioSeconds(t_ns));
      const auto wall_start = std::chrono::steady_clock::now();
      event.frame = camera_.Render(*scene_, X_physical_base, k);
      stats_.camera_wall_s += WallSecondsSince(wall_start);
      ++stats_.camera;
      sink.OnCamera(event);
      break;
    }
    case Stream::kClock:
      ++stats_.clock;
      sink.OnClock(t_ns);
      break;
    case Stream::kCount: break;
  }
}

void PhysicalSim::AdvanceTo(Nanoseconds until_ns, SimSink& sink) {
  while (true) {
    // The earliest pending event; at equal times physics first, then streams in enum order.
    const Nanoseconds physics_ns = next_physics_ns();
    Nanoseconds best_ns = std::numeric_limits<Nanoseconds>::max();
    Stream best = Stream::kCount;
    for (int s = 0; s < static_cast<int>(Stream::kCount); ++s) {
      const auto stream = static_cast<Stream>(s);
      if (!Enabled(stream)) continue;
      const Nanoseconds t = DeliveryTime(stream);
      if (t < best_ns) {
        best_ns = t;
        best = stream;
      }
    }
    if (physics_ns <= best_ns) {
      if (physics_ns >= until_ns) break;
      ProcessPhysicsBoundary();
      continue;
    }
    if (best_ns >= until_ns) break;
    Deliver(best, best_ns, sink);
  }
  now_ns_ = std::max(now_ns_, until_ns);
}

void PhysicalSim::AdvanceBy(Nanoseconds duration_ns, SimSink& sink) { AdvanceTo(now_ns_ + duration_ns, sink); }

void PhysicalSim::PlaceVehicle(double x_m, double y_m, double yaw_rad) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(yaw_rad)) {
    throw std::invalid_argument("PhysicalSim::PlaceVehicle: the pose must be finite");
  }
  state_.x = x_m;
  state_.y = y_m;
  state_.yaw = yaw_rad;
  state_.speed = 0;
  state_.accel = 0;
  state_.steer = 0;
  state_.steer_rate = 0;
  history_.clear();  // no sensor sample interpolates across the jump
}

}  // namespace svr::sim
