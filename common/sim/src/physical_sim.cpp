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
    state_ = model_.Step(state_, step_command_, NsToSeconds(step_ns_));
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
