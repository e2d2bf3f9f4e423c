#include "gateway_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "command_intake.h"
#include "conversions.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "replay_source.h"
#include "ros2_source.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/time.h"
#include "svr/dds/topics.h"
#include "svr/gateway/real_time_pacer.h"
#include "svr/gateway/sim_agents.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
#include "svr/sim/physical_sim.h"
#include "svr/vehicle/wheel_odometry.h"

namespace svr::gateway {

namespace topics = dds::topics;
namespace frames = dds::frames;

namespace {

using msgs::MakeHeader;

// While the start is held, initial state samples are repeated this often (wall time) so that
// late joiners see the robot and the clock.
constexpr std::chrono::milliseconds kHoldRepeatPeriod{50};
// How often the sim source logs its progress (debug), in simulated time.
constexpr Nanoseconds kSimProgressLogPeriodNs = 5 * kNanosecondsPerSecond;

}  // namespace

/// Publishes the physical simulator's samples as the robot's sensor topics.
class SimPublisher : public sim::SimSink {
 public:
  SimPublisher(dds::Node& node, const sim::PhysicalSim& sim) : sim_(sim) {
    imu_ = node.CreatePublisher<sensor_msgs::msg::Imu>(topics::kRealImu, dds::QosOf(topics::kRealImu).WithDepth(20));
    lidar_ = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(topics::kRealLidar, dds::QosOf(topics::kRealLidar));
    camera_ = node.CreatePublisher<sensor_msgs::msg::Image>(topics::kRealCameraImage,
                                                           dds::QosOf(topics::kRealCameraImage));
    camera_info_ = node.CreatePublisher<sensor_msgs::msg::CameraInfo>(topics::kRealCameraInfo,
                                                                     dds::QosOf(topics::kRealCameraInfo));
    wheel_odom_ = node.CreatePublisher<nav_msgs::msg::Odometry>(topics::kRealWheelOdom,
                                                               dds::QosOf(topics::kRealWheelOdom).WithDepth(10));
    ground_truth_ = node.CreatePublisher<nav_msgs::msg::Odometry>(topics::kSimGroundTruthOdom,
                                                                 dds::QosOf(topics::kSimGroundTruthOdom).WithDepth(20));
    offset_ = node.CreatePublisher<geometry_msgs::msg::TransformStamped>(topics::kSimVirtualFromReal,
                                                                        dds::QosOf(topics::kSimVirtualFromReal));
    clock_ = node.CreatePublisher<rosgraph_msgs::msg::Clock>(topics::kClock, dds::QosOf(topics::kClock));
  }

  /// Once at start (transient local): camera intrinsics and the true virtual<-real offset.
  void PublishStatic(Nanoseconds now_ns) {
    const sim::CameraConfig& camera = sim_.config().camera_model;
    camera_info_->Publish(msgs::ToCameraInfoMsg(camera, MakeHeader(now_ns, frames::kCamera)));
    geometry_msgs::msg::TransformStamped offset;
    offset.header(MakeHeader(now_ns, frames::kVirtualWorld));
    offset.child_frame_id(frames::kPhysicalWorld);
    offset.transform(msgs::ToTransformMsg(sim_.X_physical_virtual().inverse()));
    offset_->Publish(offset);
  }

  /// The state at rest before the start: clock and ground truth only.
  void PublishHold(Nanoseconds now_ns) {
    OnClock(now_ns);
    sim::GroundTruthEvent truth;
    truth.stamp_ns = now_ns;
    truth.state = sim_.state();
    truth.X_physical_base = vehicle::Pose3(sim_.state(), sim_.config().base_height_m);
    truth.X_virtual_base = sim_.X_physical_virtual().inverse() * truth.X_physical_base;
    OnGroundTruth(truth);
  }

  void OnImu(const sim::ImuEvent& event) override {
    imu_->Publish(ToImuMsg(event.sample, MakeHeader(event.stamp_ns, frames::kImu)));
  }

  void OnLidar(const sim::LidarEvent& event) override {
    lidar_->Publish(msgs::ToPointCloud2(event.scan.points, MakeHeader(event.stamp_ns, frames::kLidar)));
  }

  void OnCamera(const sim::CameraEvent& event) override {
    camera_->Publish(msgs::ToImageMsg(event.frame.rgb, "rgb8", MakeHeader(event.stamp_ns, frames::kCamera)));
  }

  void OnWheelOdometry(const sim::WheelOdometryEvent& event) override {
    reckoner_.Update(event.sample);
    wheel_odom_->Publish(
        ToWheelOdometryMsg(reckoner_.pose(), event.sample, MakeHeader(event.stamp_ns, frames::kOdom), frames::kBase));
  }

  void OnGroundTruth(const sim::GroundTruthEvent& event) override {
    ground_truth_->Publish(msgs::ToOdometryMsg(MakeHeader(event.stamp_ns, frames::kPhysicalWorld), frames::kBase,
                                               event.X_physical_base, event.twist.linear_base,
                                               event.twist.angular_base));
  }

  void OnClock(Nanoseconds now_ns) override { clock_->Publish(ToClockMsg(now_ns)); }

 private:
  const sim::PhysicalSim& sim_;
  vehicle::DeadReckoner reckoner_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Imu>> imu_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::PointCloud2>> lidar_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> camera_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::CameraInfo>> camera_info_;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> wheel_odom_;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> ground_truth_;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::TransformStamped>> offset_;
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock_;
};

struct GatewayNode::Impl {
  dds::Node& node;
  GatewayConfig config;
  vehicle::VehicleParams params;
  // The time commands are judged against under the sim and replay sources: the sim's or the
  // bag's (commands are stamped with the /clock they publish); a ros2 gateway uses the node's clock.
  std::atomic<Nanoseconds> sim_now_ns{0};
  std::unique_ptr<CommandIntake> intake;

  // sim source
  SimWorldSetup sim_setup;  // the physical world the agents' runner keeps a reference to
  std::unique_ptr<sim::PhysicalSim> sim;
  std::unique_ptr<SimAgents> sim_agents;
  std::unique_ptr<SimPublisher> sim_publisher;
  PacerStats pacer_stats;
  mutable std::mutex stats_mutex;

  std::unique_ptr<Ros2Source> ros2;
  std::unique_ptr<ReplaySource> replay;

  // A bad arbitration config fails before a world is loaded or an endpoint created.
  Impl(dds::Node& n, const GatewayConfig& c) : node(n), config(c) { config.arbitration.Validate(); }

  Nanoseconds ControlNow() const {
    return config.source == SourceKind::kRos2 ? node.Now() : sim_now_ns.load();
  }

  void CreateSim();
  void RunSim(const std::atomic<bool>& stop);
};

void GatewayNode::Impl::CreateSim() {
  if (!config.sim) throw std::invalid_argument("sim source without a sim configuration");
  sim_setup = LoadSimWorld(*config.sim, params);
  const SimWorldSetup& setup = sim_setup;
  sim = std::make_unique<sim::PhysicalSim>(setup.physical, params, setup.initial_state, config.sim->sim);
  if (setup.scenario) sim_agents = std::make_unique<SimAgents>(*setup.scenario, setup.physical, params, *sim);
  sim_now_ns = sim->now();
  sim_publisher = std::make_unique<SimPublisher>(node, *sim);
  spdlog::info("sim source: physical world '{}'{}, {} physical agents, real-time factor {}", setup.physical.name,
               setup.scenario ? ", scenario '" + setup.scenario->name + "'" : std::string(),
               sim_agents ? sim_agents->size() : 0, config.sim->pacer.real_time_factor);
}

void GatewayNode::Impl::RunSim(const std::atomic<bool>& stop) {
  sim_publisher->PublishStatic(sim->now());
  // Hold the start until a driver is there: a scenario that started before its driver
  // would begin with the robot coasting.
  if (config.wait_for_command_s > 0) {
    spdlog::info("sim: holding at t = {:.3f} s until a first valid drive command (at most {} s)",
                 NsToSeconds(sim->now()), config.wait_for_command_s);
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(config.wait_for_command_s));
    while (!stop && !intake->any_command_accepted() && std::chrono::steady_clock::now() < deadline) {
      sim_publisher->PublishHold(sim->now());
      std::this_thread::sleep_for(kHoldRepeatPeriod);
    }
    if (!intake->any_command_accepted() && !stop) {
      spdlog::warn("sim: no drive command within {} s; starting anyway (the arbiter brakes)", config.wait_for_command_s);
    }
  }
  SteadyPacerClock wall_clock;
  RealTimePacer pacer(config.sim->pacer, wall_clock);
  pacer.Start(sim->now());
  const Nanoseconds status_period = config.StatusPeriodNs();
  Nanoseconds next_status = sim->now();
  Nanoseconds next_report = sim->now();
  dds::Counter& overruns = node.GetCounter("sim pacer_overruns");
  dds::Counter& contacts = node.GetCounter("sim contacts");
  const double step_s = NsToSeconds(sim->physics_step_ns());
  std::size_t contacts_logged = 0;
  node.SetHealth(dds::Health::kOk, "");
  while (!stop) {
    const Nanoseconds now = sim->now();
    sim_now_ns = now;
    const ArbiterOutput output = intake->Arbitrate(now);
    sim->SetCommand(output.applied);
    if (now >= next_status) {
      intake->PublishStatus(now, output);
      next_status += status_period;
    }
    sim->AdvanceBy(sim->physics_step_ns(), *sim_publisher);
    if (sim_agents) sim_agents->Step(step_s);
    for (; contacts_logged < sim->contacts().size(); ++contacts_logged) {
      const sim::ContactEvent& contact = sim->contacts()[contacts_logged];
      spdlog::warn("sim: the robot hit {} '{}' at t = {:.2f} s at {:.2f} m/s{}", contact.with_agent ? "agent" : "object",
                   contact.other, contact.time_s, contact.ego_speed_mps, contact.stopped ? "; stopped" : "");
    }
    contacts.store(sim->stats().contacts);
    const PacerStats& stats = pacer.WaitUntil(sim->now());
    overruns.store(stats.overruns);
    if (now >= next_report) {
      std::lock_guard<std::mutex> lock(stats_mutex);
      pacer_stats = stats;
      next_report = now + kSimProgressLogPeriodNs;
      spdlog::debug("sim: t = {:.2f} s, real-time factor {:.2f}, {} overruns", NsToSeconds(now), stats.achieved_factor,
                    stats.overruns);
    }
  }
  std::lock_guard<std::mutex> lock(stats_mutex);
  pacer_stats = pacer.stats();
  spdlog::info("sim: stopped at t = {:.2f} s; achieved real-time factor {:.2f} (target {}), {} overruns",
               NsToSeconds(sim->now()), pacer_stats.achieved_factor, config.sim->pacer.real_time_factor,
               pacer_stats.overruns);
}

GatewayNode::GatewayNode(dds::Node& node, const GatewayConfig& config) : impl_(std::make_unique<Impl>(node, config)) {
  switch (config.source) {
    case SourceKind::kSim:
      impl_->CreateSim();
      break;
    case SourceKind::kRos2:
      impl_->ros2 = std::make_unique<Ros2Source>(node, config.ros2, impl_->params);
      break;
    case SourceKind::kReplay:
      impl_->replay = std::make_unique<ReplaySource>(node, config.replay, config.ros2.topics);
      impl_->sim_now_ns = impl_->replay->start_ns();
      break;
  }
  impl_->intake = std::make_unique<CommandIntake>(node, config.arbitration, [impl = impl_.get()] { return impl->ControlNow(); });
}

GatewayNode::~GatewayNode() = default;

void GatewayNode::Run(const std::atomic<bool>& stop) {
  switch (impl_->config.source) {
    case SourceKind::kSim:
      impl_->RunSim(stop);
      break;
    case SourceKind::kRos2:
      impl_->ros2->Run(stop, impl_->config.status_rate_hz, *impl_->intake);
      break;
    case SourceKind::kReplay:
      impl_->replay->Run(stop, impl_->config.StatusPeriodNs(), impl_->sim_now_ns, *impl_->intake);
      break;
  }
}

GatewayRunStats GatewayNode::Stats() const {
  GatewayRunStats stats;
  stats.commands_received = impl_->intake->commands_received();
  if (impl_->ros2) stats.relayed = impl_->ros2->relayed();
  if (impl_->replay) stats.relayed = impl_->replay->relayed();
  const ArbiterCounters counters = impl_->intake->counters();
  stats.commands_rejected = counters.rejected();
  stats.commands_stale = counters.stale;
  stats.watchdog_trips = counters.watchdog_trips;
  if (impl_->sim) {
    std::lock_guard<std::mutex> lock(impl_->stats_mutex);
    stats.achieved_real_time_factor = impl_->pacer_stats.achieved_factor;
    stats.pacer_overruns = impl_->pacer_stats.overruns;
    stats.sim_time_s = NsToSeconds(impl_->sim->now() - impl_->sim->config().start_ns);
  }
  return stats;
}

}  // namespace svr::gateway
