#include "policy_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "nav_msgs/msg/Odometry.h"
#include "svr/dds/timer.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/time.h"
#include "svr/policy/policy.h"
#include "svr/policy/teleop.h"
#include "svr/scenario/route.h"
#include "svr/scenario/scenario.h"
#include "svr/world/world_loader.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveMode.h"
#include "svr_msgs/msg/EmergencyStop.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/RouteCommand.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::policy {

namespace topics = dds::topics;

namespace {

// A pose older than this (node time) is not driven on: the gateway's watchdog stops the robot.
constexpr std::int64_t kMaxPoseAgeNs = 500'000'000;

world::LightState LightStateOf(std::uint8_t value) {
  switch (value) {
    case svr_msgs::msg::TrafficLight_Constants::STATE_GREEN:
      return world::LightState::kGreen;
    case svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW:
      return world::LightState::kYellow;
    default:
      return world::LightState::kRed;  // unknown values are treated as the safe state
  }
}

std::uint8_t SourceOf(const std::string& driver) {
  return driver == "teleop" ? svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN
                            : svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT;
}

}  // namespace

PolicyNodeConfig PolicyNodeConfig::FromConfig(const ConfigNode& root) {
  PolicyNodeConfig config;
  std::string scenario = root.Get<std::string>("scenario");
  if (!scenario.empty() && std::filesystem::path(scenario).is_relative() && !root.Origin().empty()) {
    scenario = (std::filesystem::path(root.Origin()).parent_path() / scenario).lexically_normal().string();
  }
  config.scenario_path = scenario;
  config.driver = root.Get<std::string>("driver", config.driver);
  const std::vector<std::string> names = PolicyNames();
  if (config.driver != "teleop" && std::find(names.begin(), names.end(), config.driver) == names.end()) {
    std::string known;
    for (const std::string& name : names) known += name + ", ";
    throw root.Error("driver", "'" + config.driver + "' is not a driver: use " + known + "or teleop");
  }
  config.rate_hz = root.GetInRange<double>("rate_hz", 1.0, 1000.0, config.rate_hz);
  config.route_command_rate_hz = root.GetInRange<double>("route_command_rate_hz", 0.1, 1000.0, config.route_command_rate_hz);
  config.announce_distance_m = root.GetInRange<double>("announce_distance_m", 0.0, 100.0, config.announce_distance_m);
  config.hold_without_pose = root.Get<bool>("hold_without_pose", config.hold_without_pose);
  if (auto teleop = root.OptionalChild("teleop")) {
    config.joystick_device = teleop->Get<std::string>("device", config.joystick_device);
    TeleopConfig& t = config.teleop;
    t.steer_axis = teleop->GetInRange<int>("steer_axis", 0, JoystickState::kMaxInputs - 1, t.steer_axis);
    t.invert_steer = teleop->Get<bool>("invert_steer", t.invert_steer);
    t.steer_gain = teleop->GetInRange<double>("steer_gain", 0.01, 100.0, t.steer_gain);
    t.throttle_axis = teleop->GetInRange<int>("throttle_axis", 0, JoystickState::kMaxInputs - 1, t.throttle_axis);
    t.brake_axis = teleop->GetInRange<int>("brake_axis", 0, JoystickState::kMaxInputs - 1, t.brake_axis);
    t.throttle.released = teleop->GetInRange<int>("throttle_released", -32767, 32767, t.throttle.released);
    t.throttle.pressed = teleop->GetInRange<int>("throttle_pressed", -32767, 32767, t.throttle.pressed);
    t.brake.released = teleop->GetInRange<int>("brake_released", -32767, 32767, t.brake.released);
    t.brake.pressed = teleop->GetInRange<int>("brake_pressed", -32767, 32767, t.brake.pressed);
    t.estop_button = teleop->GetInRange<int>("estop_button", -1, JoystickState::kMaxInputs - 1, t.estop_button);
    t.mode_button = teleop->GetInRange<int>("mode_button", -1, JoystickState::kMaxInputs - 1, t.mode_button);
    try {
      t.Validate();
    } catch (const std::invalid_argument& error) {
      throw teleop->Error("device", std::string("teleop mapping: ") + error.what());
    }
  }
  root.RejectUnknownKeys();
  return config;
}

PolicyNodeConfig PolicyNodeConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

struct PolicyNode::Impl {
  dds::Node& node;
  PolicyNodeConfig config;
  world::World twin;
  scenario::Scenario scenario;
  std::optional<scenario::Route> route;
  std::unique_ptr<Policy> driver;  // null for teleop
  std::optional<JoystickReader> joystick;
  std::optional<TeleopMapping> teleop;
  bool estop_sent = false;
  bool manual_mode = false;

  std::mutex mutex;
  std::optional<std::int64_t> pose_stamp_ns;
  world::Pose2 ego_pose;
  double ego_speed = 0;
  bool have_obstacles = false;
  std::vector<Obstacle> obstacles;
  std::map<std::string, world::LightState> lights;
  double route_s = 0;
  bool route_s_valid = false;
  HighLevelCommand command = HighLevelCommand::kFollowLane;
  std::optional<std::int64_t> start_ns;
  std::optional<std::int64_t> last_command_ns;

  std::mutex control_mutex;  // Control runs on the timer, and on inputs until the first command
  std::atomic<std::uint64_t> commands_sent{0};
  std::atomic<std::uint64_t> ticks_without_pose{0};
  std::string last_reason;

  std::unique_ptr<dds::Publisher<svr_msgs::msg::DriveCommand>> drive;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::RouteCommand>> route_command;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::EmergencyStop>> estop;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::DriveMode>> mode;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;

  Impl(dds::Node& n, const PolicyNodeConfig& c) : node(n), config(c) {
    const auto [world_path, physical_path] = scenario::ScenarioWorldPaths(config.scenario_path);
    (void)physical_path;  // the policy drives in the twin
    twin = world::LoadWorld(world_path);
    scenario = scenario::LoadScenario(config.scenario_path, twin);
    route.emplace(twin, scenario.ego.route, scenario.ego.start);
    if (config.driver != "teleop") {
      PolicyContext context;
      context.route = &*route;
      context.target_speed_mps = scenario.ego.target_speed_mps;
      driver = MakePolicy(config.driver, context);
    } else {
      joystick.emplace(JoystickReader::Open(config.joystick_device));
      teleop.emplace(config.teleop);
    }
  }

  bool privileged() const { return driver && driver->privileged(); }
  std::string DriverName() const { return driver ? driver->name() : "teleop"; }

  void CreateEndpoints();
  void Control(std::int64_t now_ns);
  void Teleop(std::int64_t now_ns);
  /// Until the first command, every input tries to drive: a sim holding its clock until a
  /// first command arrives ticks the control timer only once.
  void BootstrapControl() {
    if (driver && commands_sent.load() == 0 && node.Now() > 0) Control(node.Now());
  }
  void PublishRouteCommand(std::int64_t now_ns);
};

void PolicyNode::Impl::CreateEndpoints() {
  drive = node.CreatePublisher<svr_msgs::msg::DriveCommand>(topics::kDriveCommand, dds::QosOf(topics::kDriveCommand));
  route_command = node.CreatePublisher<svr_msgs::msg::RouteCommand>(topics::kRouteCommand, dds::QosOf(topics::kRouteCommand));
  subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
      topics::kVirtualOdom, dds::QosOf(topics::kVirtualOdom).WithDepth(50),
      [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        const Eigen::Isometry3d X = msgs::ToEigen(odom.pose().pose());
        const Eigen::Vector3d forward = X.linear().col(0);
        const double speed = odom.twist().twist().linear().x();
        if (!X.translation().allFinite() || !std::isfinite(speed)) throw std::invalid_argument("non-finite ego pose");
        {
          std::lock_guard<std::mutex> lock(mutex);
          pose_stamp_ns = msgs::ToNanoseconds(odom.header().stamp());
          ego_pose = {X.translation().x(), X.translation().y(), std::atan2(forward.y(), forward.x())};
          ego_speed = speed;
        }
        BootstrapControl();
      }));
  if (teleop) {
    estop = node.CreatePublisher<svr_msgs::msg::EmergencyStop>(topics::kEmergencyStop, dds::QosOf(topics::kEmergencyStop));
    mode = node.CreatePublisher<svr_msgs::msg::DriveMode>(topics::kDriveMode, dds::QosOf(topics::kDriveMode));
  }
  if (privileged()) {
    subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::ObstacleArray>(
        topics::kVirtualObstacles, dds::QosOf(topics::kVirtualObstacles),
        [this](const svr_msgs::msg::ObstacleArray& message, const dds::MessageInfo&) {
          std::vector<Obstacle> list;
          for (const svr_msgs::msg::Obstacle& in : message.obstacles()) {
            const Eigen::Isometry3d X = msgs::ToEigen(in.pose());
            const Eigen::Vector3d forward = X.linear().col(0);
            Obstacle obstacle;
            obstacle.id = in.id();
            obstacle.pose = {X.translation().x(), X.translation().y(), std::atan2(forward.y(), forward.x())};
            obstacle.size = Eigen::Vector2d(in.size().x(), in.size().y());
            obstacle.velocity_W = Eigen::Vector2d(in.velocity().x(), in.velocity().y());
            list.push_back(obstacle);
          }
          {
            std::lock_guard<std::mutex> lock(mutex);
            obstacles = std::move(list);
            have_obstacles = true;
          }
          BootstrapControl();
        }));
    subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::TrafficLightArray>(
        topics::kVirtualTrafficLights, dds::QosOf(topics::kVirtualTrafficLights),
        [this](const svr_msgs::msg::TrafficLightArray& message, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const svr_msgs::msg::TrafficLight& light : message.lights()) lights[light.id()] = LightStateOf(light.state());
        }));
  }
}

void PolicyNode::Impl::Control(std::int64_t now_ns) {
  std::lock_guard<std::mutex> control_lock(control_mutex);
  // One command per instant: a repeated stamp would be rejected by the gateway anyway.
  if (last_command_ns && now_ns <= *last_command_ns) return;
  // Not into the void: a reliable command written before the gateway's reader matched is
  // lost, and while the sim holds its clock for the first command there is no second chance.
  if (drive->MatchedReaders() == 0) return;
  PolicyInput input;
  bool hold = false;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const bool fresh = pose_stamp_ns && now_ns - *pose_stamp_ns <= kMaxPoseAgeNs;
    if (!fresh || (privileged() && !have_obstacles)) {
      ticks_without_pose.fetch_add(1);
      if (!config.hold_without_pose) return;  // no command: the gateway holds or brakes the robot
      hold = true;
    } else {
      if (!start_ns) start_ns = now_ns;
      const Eigen::Vector2d p(ego_pose.x, ego_pose.y);
      const world::PathProjection projection = route_s_valid ? route->ProjectNear(p, route_s, 0.5, 1.5)
                                                             : route->ProjectNear(p, route->start_s(), 0.5, 1.5);
      route_s = projection.s_m;
      route_s_valid = true;
      command = route->CommandAt(route_s, config.announce_distance_m);
      input.time_s = static_cast<double>(now_ns - *start_ns) * 1e-9;
      input.ego_pose = ego_pose;
      input.ego_speed_mps = ego_speed;
      input.command = command;
      input.obstacles = obstacles;
      input.lights = lights;
    }
  }
  DriveDecision decision;
  if (hold) {
    decision.actuators.brake = 1;
    decision.reason = "no ego pose yet: standing";
  } else {
    decision = driver->Decide(input);
  }
  svr_msgs::msg::DriveCommand message;
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  message.header().frame_id(dds::frames::kBase);
  message.steer(static_cast<float>(decision.actuators.steer));
  message.throttle(static_cast<float>(decision.actuators.throttle));
  message.brake(static_cast<float>(decision.actuators.brake));
  message.command(static_cast<std::uint8_t>(decision.command));
  message.source(SourceOf(config.driver));
  last_command_ns = now_ns;
  if (drive->Publish(message)) commands_sent.fetch_add(1);
  std::lock_guard<std::mutex> lock(mutex);
  if (decision.reason != last_reason) {
    spdlog::info("{}: {}", DriverName(), decision.reason);
    last_reason = decision.reason;
  }
}

void PolicyNode::Impl::Teleop(std::int64_t now_ns) {
  std::lock_guard<std::mutex> control_lock(control_mutex);
  if (last_command_ns && now_ns <= *last_command_ns) return;
  joystick->Poll();
  node.GetCounter("joystick malformed_events").store(joystick->malformed_events());
  if (joystick->disconnected()) {
    // No commands from a lost wheel: the gateway's watchdog brakes the robot.
    if (ticks_without_pose.fetch_add(1) == 0) spdlog::error("teleop: {} disconnected", config.joystick_device);
    return;
  }
  const TeleopOutput output = teleop->Map(joystick->state());
  if (output.estop && !estop_sent) {
    svr_msgs::msg::EmergencyStop message;
    message.header().stamp(msgs::ToTimeMsg(now_ns));
    message.engaged(true);
    message.reason("e-stop button on the joystick");
    message.source(node.name());
    estop->Publish(message);
    estop_sent = true;
    spdlog::warn("teleop: emergency stop sent");
  }
  if (output.mode_toggled) {
    manual_mode = !manual_mode;
    svr_msgs::msg::DriveMode message;
    message.header().stamp(msgs::ToTimeMsg(now_ns));
    message.mode(manual_mode ? svr_msgs::msg::DriveMode_Constants::MODE_MANUAL
                             : svr_msgs::msg::DriveMode_Constants::MODE_AUTO_EXPERT);
    message.requested_by(node.name() + " (joystick mode button)");
    mode->Publish(message);
  }
  svr_msgs::msg::DriveCommand message;
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  message.header().frame_id(dds::frames::kBase);
  message.steer(static_cast<float>(output.command.steer));
  message.throttle(static_cast<float>(output.command.throttle));
  message.brake(static_cast<float>(output.command.brake));
  {
    std::lock_guard<std::mutex> lock(mutex);
    message.command(static_cast<std::uint8_t>(command));
  }
  message.source(svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
  last_command_ns = now_ns;
  if (drive->Publish(message)) commands_sent.fetch_add(1);
}

void PolicyNode::Impl::PublishRouteCommand(std::int64_t now_ns) {
  svr_msgs::msg::RouteCommand message;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!route_s_valid) return;
    message.command(static_cast<std::uint8_t>(command));
    const scenario::Junction* next = route->NextJunction(route_s);
    message.junction(next != nullptr && command != HighLevelCommand::kFollowLane ? next->intersection : "");
    message.distance_to_junction(next != nullptr ? route->Ahead(route_s, next->s_enter_m)
                                                 : std::numeric_limits<double>::infinity());
    message.route_progress(route_s - route->start_s());
    message.route_length(route->Length());
  }
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  route_command->Publish(message);
}

PolicyNode::PolicyNode(dds::Node& node, const PolicyNodeConfig& config) : impl_(std::make_unique<Impl>(node, config)) {
  impl_->CreateEndpoints();
  spdlog::info("policy: driver '{}' on scenario '{}' ({} junctions on the route, {:.1f} m)", impl_->DriverName(),
               impl_->scenario.name, impl_->route->junctions().size(), impl_->route->Length());
}

PolicyNode::~PolicyNode() = default;

void PolicyNode::Run(const std::atomic<bool>& stop) {
  const auto period = [](double hz) { return std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / hz)); };
  dds::PeriodicTimer control(impl_->node, "control", period(impl_->config.rate_hz), [this](std::int64_t now_ns) {
    if (impl_->teleop) {
      impl_->Teleop(now_ns);
    } else {
      impl_->Control(now_ns);
    }
  });
  dds::PeriodicTimer planner(impl_->node, "route", period(impl_->config.route_command_rate_hz),
                             [this](std::int64_t now_ns) { impl_->PublishRouteCommand(now_ns); });
  impl_->node.SetHealth(dds::Health::kOk, "");
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    impl_->BootstrapControl();  // until the first command: the clock may be held
  }
}

PolicyRunStats PolicyNode::Stats() const {
  PolicyRunStats stats;
  stats.commands_sent = impl_->commands_sent.load();
  stats.ticks_without_pose = impl_->ticks_without_pose.load();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  stats.last_reason = impl_->last_reason;
  return stats;
}

}  // namespace svr::policy
