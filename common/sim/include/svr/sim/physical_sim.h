#pragma once

// The engine of the sensor gateway's `sim` source: the robot driving in the physical stand-in
// world (svr/world/perturbation.h), with its lidar, IMU, camera and wheel odometry, plus the
// ground truth only a simulator knows.
//
// Time. Simulated time is an int64 nanosecond count starting at PhysicalSimConfig::start_ns.
// The vehicle models work in double seconds since that start ("scenario time", what
// VehicleState::t, ImuSample::t, LidarScanResult::stamp_s and Scene::SetTime hold), so the
// start may be a large system-clock stamp without losing resolution in the models.
//
// Physics. The vehicle state advances in fixed steps of 1 / physics_rate_hz under the latest
// command, sampled at each step's start (zero-order hold, as a motor controller's loop would
// run). A sensor sample due between two steps sees the state integrated from the last step
// to its exact due time under that step's command, so every stream is stamped exactly at
// start + k / rate (rounded to the ns) and the physics trajectory does not depend on which
// sensors are enabled.
//
// Sensors. Each stream has its own rate and enable flag; only due and enabled sensors
// render. A lidar scan starts at its due time and sweeps for one rotation period
// (LidarConfig::rate_hz); each column fires from the lidar's true pose at its own time, so the
// vehicle's motion distorts the scan as with a real spinning lidar. The scan is delivered when
// its sweep completes, one period after its stamp (the scan start), as a driver does.
// Samples are delivered in order of delivery time; at equal times in the order ground truth,
// IMU, wheel odometry, lidar, camera, clock.
//
// Frames: P the physical world (the frame of the World given), B the base (rear-axle centre,
// raised by base_height_m; see svr/vehicle/bicycle.h), sensors mounted on B by their
// configs. V the virtual world: p_P = X_physical_virtual * p_V.
//
// Physical obstacles. The ego's footprint (vehicle::FootprintOf: length_m x width_m) is checked
// after every physics step against the physical world's standing objects — walls and curbs
// (each polyline segment a rectangle of its thickness), boxes whose base is below the ego's
// height_m, cylinders (as circles) — and against physical agents (AddAgent: a scenario's
// obstacle vehicles, moved by their owner with SetAgentPoses and drawn in the scene, so the
// camera and lidar see them). Meshes are not obstacles. The ego meeting one it did not touch
// the step before is a ContactEvent (contacts(); a pair that keeps touching counts once, and
// touching lasts until the ego is 1 cm clear).
// With stop_on_contact (the default, as a wall stops a real robot) a step whose motion would
// newly overlap an obstacle is blocked: the ego keeps its pose from before the step, speed
// and acceleration 0, steering as commanded; it can back or steer away. Obstacles that move
// onto the ego (an agent driving into it) are reported but neither push nor hold it. Sensor
// samples between two physics steps may see the ego up to one step's travel into the
// obstacle (0.5 m/s at 200 Hz: 2.5 mm).
//
// Determinism: the same world, configs (seeds included), initial state and command sequence
// (set at the same simulated times) give the same samples bit for bit, whatever the number
// of threads.
//
// Not thread-safe: one thread calls SetCommand and Advance*; sinks run on that thread.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "svr/base/time.h"
#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"
#include "svr/sim/scene.h"
#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/agent_appearance.h"
#include "svr/vehicle/imu_model.h"
#include "svr/vehicle/wheel_odometry.h"
#include "svr/world/world.h"

namespace svr::sim {

/// Rate and enable flag of one stream.
struct StreamConfig {
  bool enabled = true;
  double rate_hz = 10;  ///< > 0, at most the physics rate for IMU, odometry, ground truth, clock
};

struct PhysicalSimConfig {
  Nanoseconds start_ns = 0;     ///< simulated time of the initial state
  double physics_rate_hz = 200;  ///< fixed physics steps, in [10, 10000] Hz; 1 / rate rounds to ns
  double base_height_m = 0;     ///< height of B above the ground, >= 0 (0: the ground-contact frame)

  StreamConfig imu{true, 200};
  vehicle::ImuModelConfig imu_model;

  /// Lidar stream: enabled here, rate in lidar.rate_hz (the sweep period is the scan period).
  bool lidar_enabled = true;
  sim::LidarConfig lidar = DefaultLidar();

  StreamConfig camera{true, 15};
  sim::CameraConfig camera_model = DefaultCamera();

  StreamConfig wheel_odometry{true, 50};
  vehicle::WheelOdometryConfig wheel_odometry_model;

  StreamConfig ground_truth{true, 100};
  StreamConfig clock{true, 100};  ///< /clock ticks

  /// Contacts with physical obstacles block the ego's motion (see "Physical obstacles");
  /// false: reported only, the ego drives through as a virtual one would.
  bool stop_on_contact = true;

  /// sim::RobotLidar(): Spinning16 at 20 Hz on the robot (svr/sim/robot_sensors.h).
  static sim::LidarConfig DefaultLidar();
  /// sim::RobotCamera(): 320 x 240, 70 degrees, the LIMO-like front camera.
  static sim::CameraConfig DefaultCamera();

  /// Checks rates and heights, then the models' own Validate().
  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Sensor noise levels.
enum class NoisePreset {
  kRealistic,  ///< ImuNoise::ConsumerMems, lidar 1.5 cm range noise, odometry slip and noise
  kIdeal,      ///< no IMU, lidar or odometry noise (camera effects still come from the world)
};

/// Applies `seed` (one derived seed per sensor) and `noise` to the models of `sim`.
void ApplyNoise(std::uint64_t seed, NoisePreset noise, PhysicalSimConfig& sim);

/// Body velocity of the base in B.
struct BaseTwist {
  Eigen::Vector3d linear_base = Eigen::Vector3d::Zero();   ///< m/s, (speed, 0, 0)
  Eigen::Vector3d angular_base = Eigen::Vector3d::Zero();  ///< rad/s, (0, 0, yaw rate)
};

struct ImuEvent {
  Nanoseconds stamp_ns = 0;
  vehicle::ImuSample sample;  ///< sample.t in scenario seconds
};

struct LidarEvent {
  Nanoseconds stamp_ns = 0;  ///< scan start; per-point time_offset_s is relative to it
  Nanoseconds end_ns = 0;    ///< sweep end = delivery time
  /// scan.X_world_lidar is X_physical_lidar at stamp_ns; points in that frame as measured.
  sim::LidarScanResult scan;
};

struct CameraEvent {
  Nanoseconds stamp_ns = 0;
  std::uint64_t frame_index = 0;  ///< 0, 1, ... (also selects the image noise)
  Eigen::Isometry3d X_physical_camera = Eigen::Isometry3d::Identity();  ///< optical frame
  sim::CameraFrame frame;
};

struct WheelOdometryEvent {
  Nanoseconds stamp_ns = 0;
  vehicle::WheelOdometrySample sample;
};

struct GroundTruthEvent {
  Nanoseconds stamp_ns = 0;
  vehicle::VehicleState state;  ///< in P; state.t in scenario seconds
  Eigen::Isometry3d X_physical_base = Eigen::Isometry3d::Identity();
  /// X_virtual_base = X_physical_virtual^-1 * X_physical_base: where the twin should be.
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();
  BaseTwist twist;
};

/// The ego's footprint met a physical obstacle (see "Physical obstacles" above).
struct ContactEvent {
  Nanoseconds stamp_ns = 0;  ///< end of the physics step that met it
  double time_s = 0;         ///< the same in scenario seconds (since start_ns)
  std::string other;         ///< the static object's id in the physical world, or the agent's id
  bool with_agent = false;   ///< other is a physical agent (AddAgent)
  double ego_speed_mps = 0;  ///< the ego's speed before the step (signed: < 0 reversing)
  bool stopped = false;      ///< the step was blocked (stop_on_contact and the ego moved into it)
  Eigen::Vector2d p_physical_base = Eigen::Vector2d::Zero();  ///< rear axle after the step, in P
};

/// Receives the simulator's samples. Every method has an empty default, so a sink overrides
/// only the streams it wants. Called on the thread that calls PhysicalSim::Advance*.
class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void OnImu(const ImuEvent& /*event*/) {}
  virtual void OnLidar(const LidarEvent& /*event*/) {}
  virtual void OnCamera(const CameraEvent& /*event*/) {}
  virtual void OnWheelOdometry(const WheelOdometryEvent& /*event*/) {}
  virtual void OnGroundTruth(const GroundTruthEvent& /*event*/) {}
  virtual void OnClock(Nanoseconds /*now_ns*/) {}
};

/// How many samples of each stream were delivered, and how long rendering took (wall time).
struct PhysicalSimStats {
  std::uint64_t physics_steps = 0;
  std::uint64_t imu = 0;
  std::uint64_t lidar = 0;
  std::uint64_t camera = 0;
  std::uint64_t wheel_odometry = 0;
  std::uint64_t ground_truth = 0;
  std::uint64_t clock = 0;
  std::uint64_t contacts = 0;        ///< ContactEvents so far
  std::uint64_t blocked_steps = 0;   ///< physics steps whose motion a contact blocked
  double lidar_wall_s = 0;   ///< total wall time in LidarModel::Scan
  double camera_wall_s = 0;  ///< total wall time in CameraModel::Render
};

class PhysicalSim {
 public:
  /// @param physical_world the world the robot drives in (a physical world from
  ///        LoadPhysicalWorld / ApplyPerturbation, or any World, then X_physical_virtual is
  ///        its identity). Copied into the scene: it may be destroyed afterwards.
  /// @param initial_state the vehicle in P at start_ns; its t is ignored (set to 0).
  /// @throws std::invalid_argument if config.Validate() or params.Validate() does, or a field
  ///         of initial_state is not finite; the Scene's exceptions for a world it cannot build.
  PhysicalSim(const world::World& physical_world, const vehicle::VehicleParams& params,
              const vehicle::VehicleState& initial_state, const PhysicalSimConfig& config);
  ~PhysicalSim();
  PhysicalSim(const PhysicalSim&) = delete;
  PhysicalSim& operator=(const PhysicalSim&) = delete;

  /// The command applied from the first physics boundary not yet processed (held until
  /// replaced). AdvanceTo(t) processes the boundaries before t, so a command set after it
  /// takes effect at the first boundary at or after t. Before any SetCommand the command is
  /// ActuatorCommand{} (coasting): the node should feed the arbiter's output from the start.
  /// @throws std::invalid_argument if a field is NaN or infinite (out-of-range finite values
  ///         are clamped and counted by the bicycle model, see VehicleState::clamped_commands).
  void SetCommand(const vehicle::ActuatorCommand& command);

  /// Puts the vehicle at @p x_m, @p y_m, @p yaw_rad (rear axle in P), standing: speed,
  /// acceleration and steer 0, as a person carrying the robot back onto its lane (an
  /// evaluation's intervention). Time and the sensor streams go on from where they are;
  /// later samples see the new pose.
  /// @throws std::invalid_argument for a non-finite value.
  void PlaceVehicle(double x_m, double y_m, double yaw_rad);

  /// Runs simulated time from now() to `until_ns`, delivering every sample due in
  /// [now(), until_ns) to `sink`; afterwards now() == until_ns. Nothing happens if
  /// until_ns <= now().
  void AdvanceTo(Nanoseconds until_ns, SimSink& sink);
  /// AdvanceTo(now() + duration_ns, sink).
  void AdvanceBy(Nanoseconds duration_ns, SimSink& sink);

  /// Adds a physical agent: a dynamic obstacle drawn in the scene as @p appearance's mesh
  /// (Scene::AddAgent), reported as @p instance by camera and lidar, and checked for contacts
  /// under @p id. Invisible and not an obstacle until its first SetAgentPoses.
  /// @returns its index (0, 1, ...: the order of SetAgentPoses' poses).
  /// @throws std::invalid_argument for an empty or repeated id, an instance the physical world
  ///   uses or kNoInstance, and Scene::AddAgent's reasons.
  std::size_t AddAgent(const std::string& id, const world::AgentAppearance& appearance, world::InstanceId instance);
  /// Places every physical agent, X_physical_agent (its centre on the ground) in AddAgent
  /// order; the next physics steps check contacts against these poses.
  /// @throws std::invalid_argument unless there is one finite pose per agent.
  void SetAgentPoses(const std::vector<world::Pose2>& X_physical_agent);
  std::size_t agent_count() const { return agents_.size(); }

  /// Every contact so far, in order (see "Physical obstacles").
  const std::vector<ContactEvent>& contacts() const { return contacts_; }

  /// Current simulated time: everything before it has been delivered.
  Nanoseconds now() const { return now_ns_; }
  /// Time of the next physics step (the next time a new command takes effect).
  Nanoseconds next_physics_ns() const;
  Nanoseconds physics_step_ns() const { return step_ns_; }

  /// The vehicle at the last physics step (t in scenario seconds).
  const vehicle::VehicleState& state() const { return state_; }
  /// The true calibration offset p_P = X_physical_virtual * p_V, from the world.
  const Eigen::Isometry3d& X_physical_virtual() const { return X_physical_virtual_; }

  const PhysicalSimConfig& config() const { return config_; }
  const vehicle::VehicleParams& params() const { return model_.params(); }
  const sim::Scene& scene() const { return *scene_; }
  const PhysicalSimStats& stats() const { return stats_; }

 private:
  // A committed physics step: the state at its start and the command held during it.
  struct StepRecord {
    Nanoseconds t_ns;
    vehicle::VehicleState state;
    vehicle::ActuatorCommand command;
  };
  enum class Stream { kGroundTruth, kImu, kWheelOdometry, kLidar, kCamera, kClock, kCount };

  double ScenarioSeconds(Nanoseconds t_ns) const;
  bool Enabled(Stream stream) const;
  double RateHz(Stream stream) const;
  /// The k-th sample time of a stream: start + round(k * 1e9 / rate).
  Nanoseconds SampleTime(Stream stream, std::uint64_t k) const;
  /// When the stream's next sample is delivered (a scan: at the end of its sweep).
  Nanoseconds DeliveryTime(Stream stream) const;
  /// The state at t_ns, which must lie in the kept history or the current step.
  vehicle::VehicleState StateAt(Nanoseconds t_ns) const;
  /// Integrates the latched step (if any) to its end, then latches the latest command.
  void ProcessPhysicsBoundary();
  void Deliver(Stream stream, Nanoseconds t_ns, SimSink& sink);
  /// Checks @p next (the state after a step from state_) against the obstacles, records
  /// contacts, and returns the state the step ends in (state_'s pose, at rest, if blocked).
  vehicle::VehicleState ResolveContacts(vehicle::VehicleState next);

  // An obstacle of the physical world: a standing static object or a physical agent.
  struct Obstacle {
    std::string id;
    bool agent = false;
    bool placed = true;                // agents: after the first SetAgentPoses
    vehicle::Footprint footprint;      // rectangle; for a cylinder its bounding square
    double radius_m = -1;              // > 0: a circle of this radius at footprint.center
    bool touching = false;             // the ego met it at the last step
  };
  bool Overlaps(const Obstacle& obstacle, const vehicle::Footprint& ego) const;
  double Gap(const Obstacle& obstacle, const vehicle::Footprint& ego) const;  // m, 0 when overlapping

  PhysicalSimConfig config_;
  vehicle::BicycleModel model_;
  std::unique_ptr<sim::Scene> scene_;
  Eigen::Isometry3d X_physical_virtual_;
  vehicle::ImuModel imu_;
  sim::LidarModel lidar_;
  sim::CameraModel camera_;
  vehicle::WheelOdometry odometry_;

  Nanoseconds step_ns_;
  Nanoseconds now_ns_;
  Nanoseconds state_time_ns_;          // the last processed physics boundary
  vehicle::VehicleState state_;        // at state_time_ns_
  bool latched_ = false;               // step_command_ was latched at state_time_ns_
  vehicle::ActuatorCommand step_command_;  // held during the step from state_time_ns_
  vehicle::ActuatorCommand command_;       // latest SetCommand
  std::deque<StepRecord> history_;     // past steps, long enough for one lidar sweep
  std::vector<Obstacle> obstacles_;    // static objects first, then agents
  struct AgentSlot {
    std::size_t obstacle;              // index into obstacles_
    sim::AgentHandle handle;
    Eigen::Vector3d size;
  };
  std::vector<AgentSlot> agents_;
  std::vector<ContactEvent> contacts_;
  std::vector<world::InstanceId> used_instances_;  // by the physical world's objects and agents
  std::uint64_t next_index_[static_cast<int>(Stream::kCount)] = {};
  PhysicalSimStats stats_;
};

}  // namespace svr::sim
