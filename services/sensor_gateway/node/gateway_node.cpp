#include "gateway_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "ackermann_msgs/msg/AckermannDriveStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/time.h"
#include "svr/dds/timer.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/image.h"
#include "svr/msgs/laser_scan.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/header.h"
#include "svr/msgs/time.h"
#include "svr/sim/physical_sim.h"
#include "svr/gateway/real_time_pacer.h"
#include "svr/bag/bag_player.h"
#include "svr/bag/bag_publisher.h"
#include "svr/vehicle/wheel_odometry.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveMode.h"
#include "svr_msgs/msg/DriveStatus.h"
#include "svr_msgs/msg/EmergencyStop.h"

namespace svr::gateway {

namespace topics = dds::topics;
namespace frames = dds::frames;

namespace {

using msgs::MakeHeader;

// While the start is held, initial state samples are repeated this often (wall time) so that
// late joiners see the robot and the clock.
constexpr std::chrono::milliseconds kHoldRepeatPeriod{50};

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
    camera_info_->Publish(msgs::ToCameraInfoMsg({camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy},
                                                MakeHeader(now_ns, frames::kCamera)));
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
    sensor_msgs::msg::Imu imu;
    imu.header(MakeHeader(event.stamp_ns, frames::kImu));
    imu.orientation().w(1.0);
    imu.orientation_covariance()[0] = -1.0;  // REP 145: no orientation estimate
    imu.angular_velocity(msgs::ToVector3Msg(event.sample.gyro));
    imu.linear_acceleration(msgs::ToVector3Msg(event.sample.accel));
    imu_->Publish(imu);
  }

  void OnLidar(const sim::LidarEvent& event) override {
    lidar_->Publish(msgs::ToPointCloud2(event.scan.points, MakeHeader(event.stamp_ns, frames::kLidar)));
  }

  void OnCamera(const sim::CameraEvent& event) override {
    camera_->Publish(msgs::ToImageMsg(event.frame.rgb, "rgb8", MakeHeader(event.stamp_ns, frames::kCamera)));
  }

  void OnWheelOdometry(const sim::WheelOdometryEvent& event) override {
    reckoner_.Update(event.sample);
    const vehicle::PlanarPose& pose = reckoner_.pose();
    Eigen::Isometry3d X_odom_base = Eigen::Isometry3d::Identity();
    X_odom_base.translation() = Eigen::Vector3d(pose.x, pose.y, 0);
    X_odom_base.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    wheel_odom_->Publish(msgs::ToOdometryMsg(MakeHeader(event.stamp_ns, frames::kOdom), frames::kBase, X_odom_base,
                                             Eigen::Vector3d(event.sample.speed_m_s, 0, 0),
                                             Eigen::Vector3d(0, 0, event.sample.yaw_rate_rad_s)));
  }

  void OnGroundTruth(const sim::GroundTruthEvent& event) override {
    ground_truth_->Publish(msgs::ToOdometryMsg(MakeHeader(event.stamp_ns, frames::kPhysicalWorld), frames::kBase,
                                               event.X_physical_base, event.twist.linear_base,
                                               event.twist.angular_base));
  }

  void OnClock(Nanoseconds now_ns) override {
    rosgraph_msgs::msg::Clock clock;
    clock.clock(msgs::ToTimeMsg(now_ns));
    clock_->Publish(clock);
  }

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

  mutable std::mutex arbiter_mutex;
  CommandArbiter arbiter;
  // The time commands are judged against: the sim's time under the sim source (commands are
  // stamped with the /clock it publishes), the node's clock otherwise.
  std::atomic<Nanoseconds> sim_now_ns{0};
  std::atomic<bool> any_command_accepted{false};
  std::atomic<std::uint64_t> commands_received{0};
  std::atomic<std::uint64_t> relayed{0};
  std::atomic<double> latest_speed_m_s{0.0};

  std::unique_ptr<dds::Publisher<svr_msgs::msg::DriveStatus>> status;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;

  // sim source
  std::unique_ptr<sim::PhysicalSim> sim;
  std::unique_ptr<SimPublisher> sim_publisher;
  PacerStats pacer_stats;
  mutable std::mutex stats_mutex;

  // ros2 source
  std::vector<std::unique_ptr<dds::Publisher<dds::RawMessage>>> relay_publishers;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::PointCloud2>> scan_cloud;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::Twist>> cmd_twist;
  std::unique_ptr<dds::Publisher<ackermann_msgs::msg::AckermannDriveStamped>> cmd_ackermann;

  Impl(dds::Node& n, const GatewayConfig& c) : node(n), config(c), arbiter(c.arbitration) {}

  Nanoseconds ControlNow() const {
    return config.source == SourceKind::kRos2 ? node.Now() : sim_now_ns.load();
  }

  void CreateCommandIntake();
  void PublishStatus(Nanoseconds now_ns, const ArbiterOutput& output);
  void RunSim(const std::atomic<bool>& stop);
  void CreateRos2Relays();
  void RunRos2(const std::atomic<bool>& stop);
  void CreateReplay();
  void RunReplay(const std::atomic<bool>& stop);

  // replay source
  std::unique_ptr<bag::BagPlayer> player;
  // The clouds' and images' writers: a participant sends one message at a time, so in the
  // gateway's own a cloud's publish would hold up the IMU sample due meanwhile.
  std::unique_ptr<bag::BagPublisher> replay_publisher;
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> replay_clock;
};

void GatewayNode::Impl::CreateCommandIntake() {
  status = node.CreatePublisher<svr_msgs::msg::DriveStatus>(topics::kDriveStatus, dds::QosOf(topics::kDriveStatus));
  dds::Counter& rejected_counter = node.GetCounter("drive_cmd rejected");
  subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::DriveCommand>(
      topics::kDriveCommand, dds::QosOf(topics::kDriveCommand),
      [this, &rejected_counter](const svr_msgs::msg::DriveCommand& message, const dds::MessageInfo&) {
        commands_received.fetch_add(1);
        DriveRequest request;
        request.source = static_cast<DriveSource>(message.source());
        request.steer = message.steer();
        request.throttle = message.throttle();
        request.brake = message.brake();
        request.command = static_cast<HighLevelCommand>(message.command() <= 3 ? message.command() : 0);
        request.stamp_ns = msgs::ToNanoseconds(message.header().stamp());
        SubmitResult result;
        const Nanoseconds now = ControlNow();
        {
          std::lock_guard<std::mutex> lock(arbiter_mutex);
          result = arbiter.Submit(request, now);
        }
        if (result == SubmitResult::kAccepted) {
          any_command_accepted = true;
          return;
        }
        const std::uint64_t count = rejected_counter.fetch_add(1) + 1;
        node.GetCounter(std::string("drive_cmd rejected_") + ToString(result)).fetch_add(1);
        // Every rejection is counted; the log shows the first few and then every 100th.
        if (count <= 5 || count % 100 == 0) {
          spdlog::warn(
              "drive command from {} rejected ({}): stamp {:.3f} s at {:.3f} s, steer {:.3f} throttle {:.3f} brake "
              "{:.3f} [{} rejected so far]",
              ToString(request.source), ToString(result), NsToSeconds(request.stamp_ns), NsToSeconds(now),
              request.steer, request.throttle, request.brake, count);
        }
      }));
  subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::DriveMode>(
      topics::kDriveMode, dds::QosOf(topics::kDriveMode),
      [this](const svr_msgs::msg::DriveMode& message, const dds::MessageInfo&) {
        if (message.mode() > static_cast<std::uint8_t>(DriveMode::kAutoPolicy)) {
          node.GetCounter("drive_mode invalid").fetch_add(1);
          spdlog::warn("drive mode {} from '{}' is not a mode; ignored", message.mode(), message.requested_by());
          return;
        }
        const auto mode = static_cast<DriveMode>(message.mode());
        std::lock_guard<std::mutex> lock(arbiter_mutex);
        if (mode != arbiter.mode()) spdlog::info("drive mode {} (requested by '{}')", ToString(mode), message.requested_by());
        arbiter.SetMode(mode);
      }));
  subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::EmergencyStop>(
      topics::kEmergencyStop, dds::QosOf(topics::kEmergencyStop),
      [this](const svr_msgs::msg::EmergencyStop& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(arbiter_mutex);
        if (message.engaged()) {
          spdlog::warn("EMERGENCY STOP engaged by '{}': {}", message.source(), message.reason());
        } else if (arbiter.emergency_stop_engaged()) {
          spdlog::warn("emergency stop cleared by '{}': {}", message.source(), message.reason());
        }
        arbiter.SetEmergencyStop(message.engaged(), message.reason() + " (from " + message.source() + ")");
      }));
}

void GatewayNode::Impl::PublishStatus(Nanoseconds now_ns, const ArbiterOutput& output) {
  svr_msgs::msg::DriveStatus message;
  message.header(MakeHeader(now_ns, frames::kBase));
  switch (output.state) {
    case ArbiterState::kDriving:
      message.state(svr_msgs::msg::DriveStatus_Constants::STATE_DRIVING);
      break;
    case ArbiterState::kWatchdogStop:
      message.state(svr_msgs::msg::DriveStatus_Constants::STATE_WATCHDOG_STOP);
      break;
    case ArbiterState::kEstop:
      message.state(svr_msgs::msg::DriveStatus_Constants::STATE_ESTOP);
      break;
    case ArbiterState::kNoCommand:
      message.state(svr_msgs::msg::DriveStatus_Constants::STATE_NO_COMMAND);
      break;
  }
  message.source(static_cast<std::uint8_t>(output.source));
  {
    std::lock_guard<std::mutex> lock(arbiter_mutex);
    message.mode(static_cast<std::uint8_t>(arbiter.mode()));
    message.rejected(arbiter.counters().rejected());
  }
  message.steer(static_cast<float>(output.applied.steer));
  message.throttle(static_cast<float>(output.applied.throttle));
  message.brake(static_cast<float>(output.applied.brake));
  message.reason(output.reason);
  status->Publish(message);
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
    while (!stop && !any_command_accepted && std::chrono::steady_clock::now() < deadline) {
      sim_publisher->PublishHold(sim->now());
      std::this_thread::sleep_for(kHoldRepeatPeriod);
    }
    if (!any_command_accepted && !stop) {
      spdlog::warn("sim: no drive command within {} s; starting anyway (the arbiter brakes)", config.wait_for_command_s);
    }
  }
  SteadyPacerClock wall_clock;
  RealTimePacer pacer(config.sim->pacer, wall_clock);
  pacer.Start(sim->now());
  const Nanoseconds status_period =
      static_cast<Nanoseconds>(std::llround(static_cast<double>(kNanosecondsPerSecond) / config.status_rate_hz));
  Nanoseconds next_status = sim->now();
  Nanoseconds next_report = sim->now();
  dds::Counter& overruns = node.GetCounter("sim pacer_overruns");
  node.SetHealth(dds::Health::kOk, "");
  while (!stop) {
    const Nanoseconds now = sim->now();
    sim_now_ns = now;
    ArbiterOutput output;
    {
      std::lock_guard<std::mutex> lock(arbiter_mutex);
      output = arbiter.Output(now);
    }
    sim->SetCommand(output.applied);
    if (now >= next_status) {
      PublishStatus(now, output);
      next_status += status_period;
    }
    sim->AdvanceBy(sim->physics_step_ns(), *sim_publisher);
    const PacerStats& stats = pacer.WaitUntil(sim->now());
    overruns.store(stats.overruns);
    if (now >= next_report) {
      std::lock_guard<std::mutex> lock(stats_mutex);
      pacer_stats = stats;
      next_report = now + 5 * kNanosecondsPerSecond;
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

void GatewayNode::Impl::CreateRos2Relays() {
  const Ros2SourceConfig& ros2 = config.ros2;
  // The speed for /cmd_vel comes from the robot's odometry. Typed before raw: one participant
  // holds one type support per type (see svr::dds::Node).
  subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
      ros2.topics.odom, dds::TopicQos::Sensor(),
      [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        const double speed = odom.twist().twist().linear().x();
        if (std::isfinite(speed)) latest_speed_m_s = speed;
      }));
  for (const TopicRoute& route : ros2.topics.SensorRoutes()) {
    if (!ros2.scan.empty() && route.to == ros2.topics.svr_lidar_points) continue;  // the scan feeds it
    const std::optional<std::string> dds_type = dds::DdsTypeNameFromRos(route.type);
    if (!dds_type) throw std::invalid_argument("ros2 source: bad type name " + route.type);
    dds::TopicQos out_qos = dds::QosOf(route.to);
    relay_publishers.push_back(node.CreateRawPublisher(route.to, *dds_type, out_qos));
    dds::Publisher<dds::RawMessage>* publisher = relay_publishers.back().get();
    // Bytes are relayed as they came: our IDL types are ROS 2's, so nothing is converted.
    subscriptions.push_back(node.CreateRawSubscription(
        route.from, *dds_type, dds::TopicQos::Sensor(),
        [this, publisher](const dds::RawMessage& message, const dds::MessageInfo&) {
          if (publisher->Publish(message)) relayed.fetch_add(1);
        }));
    spdlog::info("ros2 source: {} -> {} ({})", route.from, route.to, route.type);
  }
  if (!ros2.scan.empty()) {
    scan_cloud = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(ros2.topics.svr_lidar_points,
                                                                    dds::QosOf(topics::kRealLidar));
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::LaserScan>(
        ros2.scan, dds::TopicQos::Sensor(), [this](const sensor_msgs::msg::LaserScan& scan, const dds::MessageInfo&) {
          const msgs::PlanarScanPoints points = msgs::FromLaserScan(scan);  // throws: counted drop
          if (scan_cloud->Publish(msgs::ToPointCloud2(points.scan.points, scan.header()))) relayed.fetch_add(1);
        }));
    spdlog::info("ros2 source: {} (LaserScan) -> {} (PointCloud2)", ros2.scan, ros2.topics.svr_lidar_points);
  }
  if (ros2.command_output == CommandOutput::kTwist) {
    cmd_twist = node.CreatePublisher<geometry_msgs::msg::Twist>(ros2.topics.cmd_vel, dds::TopicQos::State());
  } else {
    cmd_ackermann = node.CreatePublisher<ackermann_msgs::msg::AckermannDriveStamped>(ros2.topics.cmd_vel,
                                                                                    dds::TopicQos::State());
  }
}

void GatewayNode::Impl::RunRos2(const std::atomic<bool>& stop) {
  const double period_s = 1.0 / config.status_rate_hz;
  node.SetHealth(dds::Health::kOk, "");
  dds::PeriodicTimer timer(node, "cmd_vel", std::chrono::nanoseconds(static_cast<std::int64_t>(period_s * 1e9)),
                           [this, period_s](std::int64_t now_ns) {
                             ArbiterOutput output;
                             {
                               std::lock_guard<std::mutex> lock(arbiter_mutex);
                               output = arbiter.Output(now_ns);
                             }
                             const TwistCommand twist =
                                 TwistFromCommand(output.applied, latest_speed_m_s.load(), params, period_s);
                             if (cmd_twist) {
                               geometry_msgs::msg::Twist message;
                               message.linear().x(twist.linear_x_m_s);
                               message.angular().z(twist.angular_z_rad_s);
                               cmd_twist->Publish(message);
                             } else {
                               ackermann_msgs::msg::AckermannDriveStamped message;
                               message.header(MakeHeader(now_ns, frames::kBase));
                               message.drive().steering_angle(
                                   static_cast<float>(output.applied.steer * params.max_steer_rad));
                               message.drive().speed(static_cast<float>(twist.linear_x_m_s));
                               cmd_ackermann->Publish(message);
                             }
                             PublishStatus(now_ns, output);
                           });
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

void GatewayNode::Impl::CreateReplay() {
  bag::PlayOptions options;
  options.rate = config.replay.rate;
  options.start_offset_s = config.replay.start_offset_s;
  options.loop = config.replay.loop;
  // As `svr bag play`: a cloud's or an image's publish (up to milliseconds) on a thread of its
  // own, so it does not delay the IMU; real-time priority where permitted.
  options.own_thread_min_bytes = bag::PlayOptions::kLargeMessageBytes;
  options.realtime_priority = config.replay.realtime_priority;
  std::map<std::string, std::string> renames;  // robot driver name -> SVR name
  for (const TopicRoute& route : config.ros2.topics.SensorRoutes()) renames[route.from] = route.to;
  // Only the robot's sensors come out of a replay (and the sim's ground truth, for
  // evaluation): the bag's commands, poses and virtual topics were another run's outputs.
  player = std::make_unique<bag::BagPlayer>(config.replay.bag, bag::PlayOptions{});
  std::vector<std::string> skipped;
  std::map<std::string, bag::PublishRoute> routes;  // bag topic -> SVR topic
  for (const auto& [topic, count] : player->info().topics) {
    std::string out;
    if (renames.count(topic.name) != 0) {
      out = renames[topic.name];
    } else if (topic.name.rfind("/svr/real/", 0) == 0 ||
               (config.replay.ground_truth && topic.name.rfind("/svr/sim/", 0) == 0)) {
      out = topic.name;
    } else {
      skipped.push_back(topic.name);
      continue;
    }
    if (!dds::DdsTypeNameFromRos(topic.type)) {
      throw std::invalid_argument("replay: topic " + topic.name + " has type '" + topic.type + "'");
    }
    routes[topic.name] = {out, dds::QosOf(out)};
    options.topics.push_back(topic.name);
    spdlog::info("replay: {} ({} messages) -> {}", topic.name, count, out);
  }
  for (const std::string& topic : skipped) spdlog::info("replay: {} is not the robot's, not replayed", topic);
  if (options.topics.empty()) {
    throw std::invalid_argument("replay: bag " + config.replay.bag + " has no robot sensor topic (" +
                                config.ros2.topics.imu + ", /svr/real/..., ...)");
  }
  player = std::make_unique<bag::BagPlayer>(config.replay.bag, options);
  const std::vector<std::string> own_thread = player->own_thread_topics();
  replay_publisher = std::make_unique<bag::BagPublisher>(node, player->info(), routes, own_thread, "_replay_large");
  for (const std::string& topic : own_thread) {
    spdlog::info("replay: {} from a thread and a DDS participant of its own (large messages)", topic);
  }
  const std::string refusal = bag::RealtimePriorityRefusal(options.realtime_priority);
  if (!refusal.empty()) {
    spdlog::warn("replay: real-time priority {} refused ({}): playing with the normal scheduler, whose wake-ups are "
                 "late by milliseconds on a busy machine (the shipped unit has RestrictRealtime=yes: a drop-in with "
                 "RestrictRealtime=no and LimitRTPRIO={} allows it; replay.realtime_priority: 0 skips the attempt)",
                 options.realtime_priority, refusal, options.realtime_priority);
  }
  replay_clock = node.CreatePublisher<rosgraph_msgs::msg::Clock>(topics::kClock, dds::QosOf(topics::kClock));
  sim_now_ns = player->info().starting_time_ns;
}

void GatewayNode::Impl::RunReplay(const std::atomic<bool>& stop) {
  node.SetHealth(dds::Health::kOk, "");
  spdlog::warn("replay: drive commands are arbitrated and reported on {}, but a recording cannot be steered",
               topics::kDriveStatus);
  const Nanoseconds status_period =
      static_cast<Nanoseconds>(std::llround(static_cast<double>(kNanosecondsPerSecond) / config.status_rate_hz));
  Nanoseconds next_status = 0;
  dds::Counter& failed = node.GetCounter("replay publish_failed");
  const bag::PlayStats stats = player->Play(
      [&](const bag::BagMessage& message) {
        if (!replay_publisher->Publish(message)) failed.fetch_add(1);
        relayed.fetch_add(1);
      },
      [&] { return stop.load(); },
      [&](std::int64_t bag_time_ns) {
        sim_now_ns = bag_time_ns;
        rosgraph_msgs::msg::Clock tick;
        tick.clock(msgs::ToTimeMsg(bag_time_ns));
        replay_clock->Publish(tick);
        if (bag_time_ns >= next_status) {
          ArbiterOutput output;
          {
            std::lock_guard<std::mutex> lock(arbiter_mutex);
            output = arbiter.Output(bag_time_ns);
          }
          PublishStatus(bag_time_ns, output);
          next_status = bag_time_ns + status_period;
        }
      });
  spdlog::info("replay: {} messages played{}", stats.messages, stop ? " (stopped)" : ", end of the bag");
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

GatewayNode::GatewayNode(dds::Node& node, const GatewayConfig& config) : impl_(std::make_unique<Impl>(node, config)) {
  switch (config.source) {
    case SourceKind::kSim: {
      if (!config.sim) throw std::invalid_argument("sim source without a sim configuration");
      SimWorldSetup setup = LoadSimWorld(*config.sim, impl_->params);
      impl_->sim = std::make_unique<sim::PhysicalSim>(setup.physical, impl_->params, setup.initial_state, config.sim->sim);
      impl_->sim_now_ns = impl_->sim->now();
      impl_->sim_publisher = std::make_unique<SimPublisher>(node, *impl_->sim);
      spdlog::info("sim source: physical world '{}'{}, real-time factor {}", setup.physical.name,
                   setup.scenario ? ", scenario '" + setup.scenario->name + "'" : std::string(),
                   config.sim->pacer.real_time_factor);
      break;
    }
    case SourceKind::kRos2:
      impl_->CreateRos2Relays();
      break;
    case SourceKind::kReplay:
      impl_->CreateReplay();
      break;
  }
  impl_->CreateCommandIntake();
}

GatewayNode::~GatewayNode() = default;

void GatewayNode::Run(const std::atomic<bool>& stop) {
  switch (impl_->config.source) {
    case SourceKind::kSim:
      impl_->RunSim(stop);
      break;
    case SourceKind::kRos2:
      impl_->RunRos2(stop);
      break;
    case SourceKind::kReplay:
      impl_->RunReplay(stop);
      break;
  }
}

GatewayRunStats GatewayNode::Stats() const {
  GatewayRunStats stats;
  stats.commands_received = impl_->commands_received.load();
  stats.relayed = impl_->relayed.load();
  {
    std::lock_guard<std::mutex> lock(impl_->arbiter_mutex);
    stats.commands_rejected = impl_->arbiter.counters().rejected();
    stats.commands_stale = impl_->arbiter.counters().stale;
    stats.watchdog_trips = impl_->arbiter.counters().watchdog_trips;
  }
  if (impl_->sim) {
    std::lock_guard<std::mutex> lock(impl_->stats_mutex);
    stats.achieved_real_time_factor = impl_->pacer_stats.achieved_factor;
    stats.pacer_overruns = impl_->pacer_stats.overruns;
    stats.sim_time_s = NsToSeconds(impl_->sim->now() - impl_->sim->config().start_ns);
  }
  return stats;
}

}  // namespace svr::gateway
