#include "policy_node.h"

#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "conversions.h"
#include "svr/base/log_throttle.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Image.h"
#include "svr/dds/timer.h"
#include "svr/dds/topics.h"
#include "svr/policy/cil_policy.h"
#include "svr/policy/control_state.h"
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

constexpr auto kStopPollPeriod = std::chrono::milliseconds(20);

/// Every this-many network decisions the cil driver's decide times are logged (about 20 s of
/// the 15 Hz camera).
constexpr std::uint64_t kDecideTimesLogEvery = 300;

}  // namespace

struct PolicyNode::Impl {
  dds::Node& node;
  PolicyNodeConfig config;
  world::World twin;
  scenario::Scenario scenario;
  std::unique_ptr<Policy> driver;  // null for teleop
  CilPolicy* cil = nullptr;        // the driver, when it is "cil"
  std::optional<JoystickReader> joystick;
  std::optional<TeleopSession> teleop;

  std::mutex mutex;  // guards state and last_reason
  std::optional<ControlState> state;
  std::string last_reason;

  std::mutex control_mutex;  // Control runs on the timer, and on inputs until the first command
  CommandStamps command_stamps;
  std::atomic<std::uint64_t> commands_sent{0};
  std::atomic<std::uint64_t> ticks_without_pose{0};

  // Driver cil: images in, and the worker that decides on each (the DDS callback only stores).
  std::atomic<std::uint64_t> images_accepted{0};
  std::array<std::atomic<std::uint64_t>, kCameraDropKinds> images_dropped{};  // by CameraDrop
  std::mutex image_mutex;
  std::condition_variable image_ready;
  bool image_pending = false;  // guarded by image_mutex
  bool camera_stale = false;   // timer thread only: the health reported
  std::uint64_t decide_times_logged_at = 0;  // under control_mutex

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
    scenario::Route route(twin, scenario.ego.route, scenario.ego.start);
    if (config.driver == "cil") {
      std::unique_ptr<CilPolicy> learned = MakeCilPolicy(config.cil, scenario.ego.target_speed_mps);
      cil = learned.get();
      driver = std::move(learned);
    } else if (config.driver != "teleop") {
      PolicyContext context;
      context.route = &route;
      context.target_speed_mps = scenario.ego.target_speed_mps;
      driver = MakePolicy(config.driver, context);
    } else {
      joystick.emplace(JoystickReader::Open(config.joystick_device));
      teleop.emplace(config.teleop);
    }
    state.emplace(std::move(route), ControlStateConfig{config.announce_distance_m, config.hold_without_pose, privileged()});
  }

  bool privileged() const { return driver && driver->privileged(); }
  std::string DriverName() const { return driver ? driver->name() : "teleop"; }

  void CreateEndpoints();
  void Control(std::int64_t now_ns);
  void Teleop(std::int64_t now_ns);
  void BootstrapControl() {
    if (driver && ShouldTryFirstCommand(commands_sent.load(), node.Now())) Control(node.Now());
  }
  void PublishRouteCommand(std::int64_t now_ns);

  void OnImage(const sensor_msgs::msg::Image& message);
  /// Driver cil, on its own thread: one decision per accepted image, until @p stop.
  void DecideOnImages(const std::atomic<bool>& stop);
  /// Driver cil, at the control rate: brake (the driver's own stale-image decision) while
  /// there is no image at most max_image_age_s old, and report it in the health.
  void CheckCamera(std::int64_t now_ns);
  void UpdateCilCounters();  // with control_mutex held
};

void PolicyNode::Impl::CreateEndpoints() {
  drive = node.CreatePublisher<svr_msgs::msg::DriveCommand>(topics::kDriveCommand, dds::QosOf(topics::kDriveCommand));
  route_command = node.CreatePublisher<svr_msgs::msg::RouteCommand>(topics::kRouteCommand, dds::QosOf(topics::kRouteCommand));
  subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
      topics::kVirtualOdom, dds::QosOf(topics::kVirtualOdom).WithDepth(50),
      [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        const EgoState ego = ToEgoState(odom);
        {
          std::lock_guard<std::mutex> lock(mutex);
          state->SetEgo(ego);
        }
        BootstrapControl();
      }));
  if (teleop) {
    estop = node.CreatePublisher<svr_msgs::msg::EmergencyStop>(topics::kEmergencyStop, dds::QosOf(topics::kEmergencyStop));
    mode = node.CreatePublisher<svr_msgs::msg::DriveMode>(topics::kDriveMode, dds::QosOf(topics::kDriveMode));
  }
  if (cil != nullptr) {
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
        config.cil.image_topic, dds::QosOf(config.cil.image_topic),
        [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) { OnImage(image); }));
  }
  if (privileged()) {
    subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::ObstacleArray>(
        topics::kVirtualObstacles, dds::QosOf(topics::kVirtualObstacles),
        [this](const svr_msgs::msg::ObstacleArray& message, const dds::MessageInfo&) {
          std::vector<Obstacle> obstacles = ToObstacles(message);
          {
            std::lock_guard<std::mutex> lock(mutex);
            state->SetObstacles(std::move(obstacles));
          }
          BootstrapControl();
        }));
    subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::TrafficLightArray>(
        topics::kVirtualTrafficLights, dds::QosOf(topics::kVirtualTrafficLights),
        [this](const svr_msgs::msg::TrafficLightArray& message, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const svr_msgs::msg::TrafficLight& light : message.lights()) {
            state->SetLight(light.id(), ToLightState(light.state()));
          }
        }));
  }
}

void PolicyNode::Impl::Control(std::int64_t now_ns) {
  std::lock_guard<std::mutex> control_lock(control_mutex);
  if (!command_stamps.IsNew(now_ns)) return;
  // Not into the void: a reliable command written before the gateway's reader matched is
  // lost, and while the sim holds its clock for the first command there is no second chance.
  if (drive->MatchedReaders() == 0) return;
  ControlTick tick;
  {
    std::lock_guard<std::mutex> lock(mutex);
    tick = state->Tick(now_ns);
  }
  if (tick.action != TickAction::kDrive) ticks_without_pose.fetch_add(1);
  if (tick.action == TickAction::kSkip) return;  // no command: the gateway holds or brakes the robot
  const DriveDecision decision = tick.action == TickAction::kHold ? HoldDecision() : driver->Decide(tick.input);
  const svr_msgs::msg::DriveCommand message =
      ToDriveCommandMsg(now_ns, decision.actuators, decision.command, DriveSourceOf(config.driver));
  command_stamps.Sent(now_ns);
  if (drive->Publish(message)) commands_sent.fetch_add(1);
  if (cil != nullptr) UpdateCilCounters();
  std::lock_guard<std::mutex> lock(mutex);
  if (decision.reason != last_reason) {
    spdlog::info("{}: {}", DriverName(), decision.reason);
    last_reason = decision.reason;
  }
}

void PolicyNode::Impl::OnImage(const sensor_msgs::msg::Image& message) {
  CameraIntake intake = TakeCameraImage(message);
  if (!intake.image) {
    const char* what = ToString(intake.drop);
    const std::uint64_t dropped = images_dropped[static_cast<std::size_t>(intake.drop)].fetch_add(1) + 1;
    node.GetCounter(std::string("camera image ") + what).fetch_add(1);
    if (base::WorthALogLine(dropped)) {
      spdlog::warn("camera image on {} dropped ({} {} so far): {}", config.cil.image_topic, dropped, what, intake.why);
    }
    return;
  }
  images_accepted.fetch_add(1);
  node.GetCounter("camera image accepted").fetch_add(1);
  {
    std::lock_guard<std::mutex> lock(mutex);
    state->SetCamera(std::move(*intake.image));
  }
  {
    std::lock_guard<std::mutex> lock(image_mutex);
    image_pending = true;
  }
  image_ready.notify_one();
}

void PolicyNode::Impl::DecideOnImages(const std::atomic<bool>& stop) {
  while (!stop) {
    {
      std::unique_lock<std::mutex> lock(image_mutex);
      if (!image_ready.wait_for(lock, kStopPollPeriod, [this] { return image_pending; })) continue;
      image_pending = false;
    }
    Control(node.Now());
  }
}

void PolicyNode::Impl::CheckCamera(std::int64_t now_ns) {
  bool stale = true;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (const std::optional<CameraImage>& camera = state->camera()) stale = !cil->config().IsFresh(camera->stamp_ns, now_ns);
  }
  if (stale != camera_stale) {
    camera_stale = stale;
    if (stale) {
      const std::string why = "no camera image on " + config.cil.image_topic + " at most " +
                              std::to_string(config.cil.max_image_age_s) + " s old: braking";
      spdlog::warn("cil: {}", why);
      node.SetHealth(dds::Health::kWarn, why);
    } else {
      spdlog::info("cil: camera images on {} again", config.cil.image_topic);
      node.SetHealth(dds::Health::kOk, "");
    }
  }
  if (stale) Control(now_ns);  // the driver brakes on a missing or old image
}

void PolicyNode::Impl::UpdateCilCounters() {
  const CilPolicyStats stats = cil->stats();
  for (const auto& [name, value] : stats.Counters()) node.GetCounter(name).store(value);
  if (stats.decisions > 0 && stats.decisions % kDecideTimesLogEvery == 0 && stats.decisions != decide_times_logged_at) {
    decide_times_logged_at = stats.decisions;
    spdlog::info("cil: {}", stats.DecideTimes());
  }
}

void PolicyNode::Impl::Teleop(std::int64_t now_ns) {
  std::lock_guard<std::mutex> control_lock(control_mutex);
  if (!command_stamps.IsNew(now_ns)) return;
  joystick->Poll();
  node.GetCounter("joystick malformed_events").store(joystick->malformed_events());
  if (joystick->disconnected()) {
    // No commands from a lost wheel: the gateway's watchdog brakes the robot.
    if (ticks_without_pose.fetch_add(1) == 0) spdlog::error("teleop: {} disconnected", config.joystick_device);
    return;
  }
  const TeleopStep step = teleop->Step(joystick->state());
  if (step.send_estop) {
    estop->Publish(ToJoystickEStopMsg(now_ns, node.name()));
    spdlog::warn("teleop: emergency stop sent");
  }
  if (step.manual_mode) mode->Publish(ToJoystickDriveModeMsg(now_ns, *step.manual_mode, node.name()));
  HighLevelCommand command;
  {
    std::lock_guard<std::mutex> lock(mutex);
    command = state->progress().command();
  }
  const svr_msgs::msg::DriveCommand message = ToDriveCommandMsg(
      now_ns, step.command, command, svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
  command_stamps.Sent(now_ns);
  if (drive->Publish(message)) commands_sent.fetch_add(1);
}

void PolicyNode::Impl::PublishRouteCommand(std::int64_t now_ns) {
  std::optional<RouteReport> report;
  {
    std::lock_guard<std::mutex> lock(mutex);
    report = state->progress().Report();
  }
  if (report) route_command->Publish(ToRouteCommandMsg(*report, now_ns));
}

PolicyNode::PolicyNode(dds::Node& node, const PolicyNodeConfig& config) : impl_(std::make_unique<Impl>(node, config)) {
  impl_->CreateEndpoints();
  const scenario::Route& route = impl_->state->progress().route();
  spdlog::info("policy: driver '{}' on scenario '{}' ({} junctions on the route, {:.1f} m)", impl_->DriverName(),
               impl_->scenario.name, route.junctions().size(), route.Length());
  if (impl_->cil != nullptr) spdlog::info("cil: camera {}, {}", impl_->config.cil.image_topic, impl_->cil->Describe());
}

PolicyNode::~PolicyNode() = default;

void PolicyNode::Run(const std::atomic<bool>& stop) {
  const std::chrono::nanoseconds control_period(impl_->config.ControlPeriodNs());
  dds::PeriodicTimer control(impl_->node, "control", control_period, [this](std::int64_t now_ns) {
    if (impl_->teleop) {
      impl_->Teleop(now_ns);
    } else if (impl_->cil != nullptr) {
      impl_->CheckCamera(now_ns);  // decisions come with the images (DecideOnImages)
    } else {
      impl_->Control(now_ns);
    }
  });
  const std::chrono::nanoseconds route_period(impl_->config.RouteCommandPeriodNs());
  dds::PeriodicTimer planner(impl_->node, "route", route_period,
                             [this](std::int64_t now_ns) { impl_->PublishRouteCommand(now_ns); });
  impl_->node.SetHealth(dds::Health::kOk, "");
  std::thread decider;
  if (impl_->cil != nullptr) decider = std::thread([this, &stop] { impl_->DecideOnImages(stop); });
  while (!stop) {
    std::this_thread::sleep_for(kStopPollPeriod);
    impl_->BootstrapControl();  // until the first command: the clock may be held
  }
  if (decider.joinable()) decider.join();
}

PolicyRunStats PolicyNode::Stats() const {
  PolicyRunStats stats;
  stats.commands_sent = impl_->commands_sent.load();
  stats.ticks_without_pose = impl_->ticks_without_pose.load();
  stats.images_accepted = impl_->images_accepted.load();
  const auto& dropped = impl_->images_dropped;
  stats.images_wrong_encoding = dropped[static_cast<std::size_t>(CameraDrop::kWrongEncoding)].load();
  stats.images_malformed = dropped[static_cast<std::size_t>(CameraDrop::kMalformed)].load();
  stats.images_wrong_size = dropped[static_cast<std::size_t>(CameraDrop::kWrongSize)].load();
  if (impl_->cil != nullptr) {
    std::lock_guard<std::mutex> control_lock(impl_->control_mutex);
    stats.cil = impl_->cil->stats();
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  stats.last_reason = impl_->last_reason;
  return stats;
}

}  // namespace svr::policy
