#include "virtual_world_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <iomanip>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/time.h"
#include "svr/dds/timer.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/image.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/header.h"
#include "svr/msgs/time.h"
#include "svr/scenario/episode_monitor.h"
#include "svr/scenario/route.h"
#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/virtual_world/pose_buffer.h"
#include "svr/virtual_world/virtual_world.h"
#include "svr_msgs/msg/CollisionEvent.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/ScenarioState.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::virtual_world {

namespace topics = dds::topics;
namespace frames = dds::frames;

namespace {

using msgs::MakeHeader;

geometry_msgs::msg::PoseStamped PoseStampedOf(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_base) {
  geometry_msgs::msg::PoseStamped pose;
  pose.header(MakeHeader(stamp_ns, frames::kVirtualWorld));
  pose.pose(msgs::ToPoseMsg(X_virtual_base));
  return pose;
}

std::uint8_t LightStateValue(world::LightState state) {
  switch (state) {
    case world::LightState::kRed:
      return svr_msgs::msg::TrafficLight_Constants::STATE_RED;
    case world::LightState::kYellow:
      return svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW;
    case world::LightState::kGreen:
      return svr_msgs::msg::TrafficLight_Constants::STATE_GREEN;
  }
  return svr_msgs::msg::TrafficLight_Constants::STATE_RED;
}

vehicle::VehicleState PlanarStateOf(const PoseSample& pose) {
  vehicle::VehicleState state;
  state.x = pose.p_virtual_base.x();
  state.y = pose.p_virtual_base.y();
  state.yaw = pose.Yaw();
  // Speed along the heading: the twist is in V.
  state.speed = pose.v_virtual_base.x() * std::cos(state.yaw) + pose.v_virtual_base.y() * std::sin(state.yaw);
  return state;
}

std::string FormatSeconds(double s) {
  if (!std::isfinite(s)) return "none";
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << s << " s";
  return out.str();
}

}  // namespace

VirtualWorldNodeConfig VirtualWorldNodeConfig::FromConfig(const ConfigNode& root) {
  VirtualWorldNodeConfig config;
  config.world = VirtualWorldConfig::FromYaml(root.Child("virtual_world"));
  if (auto node = root.OptionalChild("node")) {
    const std::string ego_pose = node->Get<std::string>("ego_pose", "passthrough");
    if (ego_pose == "passthrough") {
      config.ego_pose = EgoPoseSource::kPassthrough;
    } else if (ego_pose == "colocation") {
      config.ego_pose = EgoPoseSource::kColocation;
    } else {
      throw node->Error("ego_pose", "'" + ego_pose + "' is not a pose source: use passthrough or colocation");
    }
    const std::string calibration = node->Get<std::string>("passthrough_calibration", "ground_truth");
    if (calibration != "ground_truth" && calibration != "config") {
      throw node->Error("passthrough_calibration", "'" + calibration + "': use ground_truth or config");
    }
    config.calibration_from_ground_truth = calibration == "ground_truth";
    config.render_lidar = node->Get<bool>("render_lidar", config.render_lidar);
    config.render_camera = node->Get<bool>("render_camera", config.render_camera);
    config.publish_static_map = node->Get<bool>("publish_static_map", config.publish_static_map);
    config.exit_when_finished = node->Get<bool>("exit_when_finished", config.exit_when_finished);
    config.progress_period_s = node->GetInRange<double>("progress_period_s", 0.1, 3600.0, config.progress_period_s);
    config.min_progress_m = node->GetInRange<double>("min_progress_m", 0.0, 1e6, config.min_progress_m);
  }
  root.RejectUnknownKeys();
  config.render_lidar = config.render_lidar && config.world.lidar_enabled;
  config.render_camera = config.render_camera && config.world.camera_enabled;
  return config;
}

VirtualWorldNodeConfig VirtualWorldNodeConfig::LoadFile(const std::string& path) {
  return FromConfig(ConfigNode::LoadFile(path));
}

std::string ScenarioSummary::ToTable() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "| scenario | " << scenario << " (" << world << ") |\n|---|---|\n";
  out << "| outcome | " << (!finished ? "NOT FINISHED" : passed ? "passed" : "FAILED") << " |\n";
  if (!message.empty()) out << "| why | " << message << " |\n";
  out << "| scenario time | " << scenario_time_s << " s |\n";
  out << "| distance driven | " << distance_m << " m |\n";
  out << "| route progress | " << route_progress_m << " m |\n";
  out << "| collisions with virtual agents | " << collisions << " |\n";
  out << "| interventions (left the road) | " << road_exits << " |\n";
  out << "| missed turns | " << missed_turns << " (junctions passed: " << junctions_passed << ") |\n";
  out << "| min time-to-collision | " << FormatSeconds(min_time_to_collision_s) << " |\n";
  out << "| virtual lidar / camera renders | " << lidar_renders << " / " << camera_renders << " |\n";
  out << "| real frames not rendered (busy) | " << renders_skipped << " |\n";
  out << "| ticks/renders without a current ego pose | " << stale_poses << " |\n";
  return out.str();
}

std::string ScenarioSummary::ToYaml() const {
  std::ostringstream out;
  out << "scenario: " << scenario << "\nworld: " << world << "\nfinished: " << (finished ? "true" : "false")
      << "\npassed: " << (passed ? "true" : "false") << "\nscenario_time_s: " << scenario_time_s
      << "\ndistance_m: " << distance_m << "\nroute_progress_m: " << route_progress_m << "\ncollisions: " << collisions
      << "\nroad_exits: " << road_exits << "\nmissed_turns: " << missed_turns
      << "\njunctions_passed: " << junctions_passed << "\nmin_time_to_collision_s: "
      << (std::isfinite(min_time_to_collision_s) ? std::to_string(min_time_to_collision_s) : std::string(".inf"))
      << "\nlidar_renders: " << lidar_renders << "\ncamera_renders: " << camera_renders
      << "\nrenders_skipped: " << renders_skipped << "\nstale_poses: " << stale_poses << "\nmessage: \""
      << message << "\"\n";
  return out.str();
}

struct VirtualWorldNode::Impl {
  dds::Node& node;
  VirtualWorldNodeConfig config;

  // The twin and everything that reads it: one mutex (VirtualWorld is single-threaded).
  mutable std::mutex world_mutex;
  VirtualWorld world;
  scenario::EpisodeMonitor monitor;
  double min_progress_m;
  std::optional<scenario::EpisodeOutcome> outcome;  // once finished
  double next_progress_log_s = 0;

  std::mutex pose_mutex;
  PoseBuffer poses;
  std::optional<PassthroughColocation> passthrough;
  std::optional<std::int64_t> last_ground_truth_ns;
  std::atomic<std::uint64_t> stale_poses{0};

  // Render requests: only the newest pending one per sensor is kept.
  std::mutex render_mutex;
  std::condition_variable render_wake;
  std::optional<std::int64_t> pending_lidar_ns;
  std::optional<std::int64_t> pending_camera_ns;
  bool render_stop = false;
  std::atomic<std::uint64_t> lidar_renders{0};
  std::atomic<std::uint64_t> camera_renders{0};
  std::atomic<std::uint64_t> renders_skipped{0};
  std::atomic<bool> finished{false};

  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> virtual_odom;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::PointCloud2>> lidar;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::PoseStamped>> lidar_pose;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> camera_rgb;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> camera_depth;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> camera_instances;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::PoseStamped>> camera_pose;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::CameraInfo>> camera_info;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::ObstacleArray>> obstacles;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::TrafficLightArray>> lights;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::CollisionEvent>> collisions;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::ScenarioState>> state;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::PointCloud2>> static_map;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;

  Impl(dds::Node& n, const VirtualWorldNodeConfig& c)
      : node(n),
        config(c),
        world(c.world),
        monitor(world.twin(),
                scenario::Route(world.twin(), world.scenario().ego.route, world.scenario().ego.start),
                c.world.ego),
        min_progress_m(c.min_progress_m),
        poses(c.world.pose_buffer) {}

  void CreateEndpoints();
  void OnEgoPose(const PoseSample& sample);
  void Tick(std::int64_t t_ns);
  void PublishTick(std::int64_t t_ns, const StepResult& step);
  void RepublishState();
  std::optional<std::int64_t> last_tick_ns;
  void RenderLoop();
  std::optional<Eigen::Isometry3d> EgoPoseAt(std::int64_t t_ns);
  ScenarioSummary Summary() const;
};

void VirtualWorldNode::Impl::CreateEndpoints() {
  obstacles = node.CreatePublisher<svr_msgs::msg::ObstacleArray>(topics::kVirtualObstacles,
                                                                 dds::QosOf(topics::kVirtualObstacles));
  lights = node.CreatePublisher<svr_msgs::msg::TrafficLightArray>(topics::kVirtualTrafficLights,
                                                                  dds::QosOf(topics::kVirtualTrafficLights));
  collisions = node.CreatePublisher<svr_msgs::msg::CollisionEvent>(
      topics::kVirtualCollisions, dds::QosOf(topics::kVirtualCollisions).WithDepth(100));
  state = node.CreatePublisher<svr_msgs::msg::ScenarioState>(topics::kScenarioState, dds::QosOf(topics::kScenarioState));
  static_map = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(topics::kVirtualStaticMap,
                                                                  dds::QosOf(topics::kVirtualStaticMap));
  if (config.render_lidar) {
    lidar = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(topics::kVirtualLidar, dds::QosOf(topics::kVirtualLidar));
    lidar_pose = node.CreatePublisher<geometry_msgs::msg::PoseStamped>(topics::kVirtualLidarPose,
                                                                      dds::QosOf(topics::kVirtualLidarPose));
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
        topics::kRealLidar, dds::QosOf(topics::kRealLidar),
        [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(render_mutex);
          if (pending_lidar_ns) renders_skipped.fetch_add(1);
          pending_lidar_ns = msgs::ToNanoseconds(cloud.header().stamp());
          render_wake.notify_one();
        }));
  }
  if (config.render_camera) {
    camera_rgb = node.CreatePublisher<sensor_msgs::msg::Image>(topics::kVirtualCameraImage,
                                                              dds::QosOf(topics::kVirtualCameraImage));
    camera_depth = node.CreatePublisher<sensor_msgs::msg::Image>(topics::kVirtualCameraDepth,
                                                                dds::QosOf(topics::kVirtualCameraDepth));
    camera_instances = node.CreatePublisher<sensor_msgs::msg::Image>(topics::kVirtualCameraInstances,
                                                                    dds::QosOf(topics::kVirtualCameraInstances));
    camera_pose = node.CreatePublisher<geometry_msgs::msg::PoseStamped>(topics::kVirtualCameraPose,
                                                                       dds::QosOf(topics::kVirtualCameraPose));
    camera_info = node.CreatePublisher<sensor_msgs::msg::CameraInfo>(topics::kVirtualCameraInfo,
                                                                    dds::QosOf(topics::kVirtualCameraInfo));
    const sim::CameraConfig camera = config.world.VirtualCamera();
    camera_info->Publish(msgs::ToCameraInfoMsg({camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy},
                                               MakeHeader(node.Now(), frames::kCamera)));
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
        topics::kRealCameraImage, dds::QosOf(topics::kRealCameraImage),
        [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(render_mutex);
          if (pending_camera_ns) renders_skipped.fetch_add(1);
          pending_camera_ns = msgs::ToNanoseconds(image.header().stamp());
          render_wake.notify_one();
        }));
  }

  if (config.ego_pose == EgoPoseSource::kPassthrough) {
    virtual_odom = node.CreatePublisher<nav_msgs::msg::Odometry>(topics::kVirtualOdom,
                                                                dds::QosOf(topics::kVirtualOdom).WithDepth(50));
    if (!config.calibration_from_ground_truth) passthrough.emplace(config.world.passthrough);
    if (config.calibration_from_ground_truth) {
      subscriptions.push_back(node.CreateSubscription<geometry_msgs::msg::TransformStamped>(
          topics::kSimVirtualFromReal, dds::QosOf(topics::kSimVirtualFromReal),
          [this](const geometry_msgs::msg::TransformStamped& offset, const dds::MessageInfo&) {
            PassthroughConfig calibrated = config.world.passthrough;
            calibrated.X_virtual_physical = msgs::ToEigen(offset.transform());
            std::lock_guard<std::mutex> lock(pose_mutex);
            if (!passthrough) {
              spdlog::info("passthrough colocation: calibration from the sim's ground truth");
              passthrough.emplace(calibrated);
            }
          }));
    }
    subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
        topics::kSimGroundTruthOdom, dds::QosOf(topics::kSimGroundTruthOdom).WithDepth(50),
        [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
          PhysicalPoseSample sample;
          sample.t_ns = msgs::ToNanoseconds(odom.header().stamp());
          sample.X_physical_base = msgs::ToEigen(odom.pose().pose());
          const Eigen::Matrix3d R = sample.X_physical_base.linear();
          sample.v_physical_base = R * msgs::ToEigen(odom.twist().twist().linear());
          sample.w_physical_base = R * msgs::ToEigen(odom.twist().twist().angular());
          std::vector<PoseSample> released;
          {
            std::lock_guard<std::mutex> lock(pose_mutex);
            if (!passthrough) return;  // no calibration yet
            // While the sim holds its start it repeats the initial sample: keep the first.
            if (last_ground_truth_ns && sample.t_ns <= *last_ground_truth_ns) {
              node.GetCounter("ground_truth repeated_or_old").fetch_add(1);
              return;
            }
            last_ground_truth_ns = sample.t_ns;
            released = passthrough->Push(sample);
          }
          for (const PoseSample& pose : released) {
            OnEgoPose(pose);
            const Eigen::Matrix3d R_virtual_base = pose.q_virtual_base.toRotationMatrix();
            virtual_odom->Publish(msgs::ToOdometryMsg(MakeHeader(pose.t_ns, frames::kVirtualWorld), frames::kBase,
                                                      pose.X_virtual_base(),
                                                      R_virtual_base.transpose() * pose.v_virtual_base,
                                                      R_virtual_base.transpose() * pose.w_virtual_base));
          }
        }));
  } else {
    subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
        topics::kVirtualOdom, dds::QosOf(topics::kVirtualOdom).WithDepth(50),
        [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
          PoseSample pose;
          pose.t_ns = msgs::ToNanoseconds(odom.header().stamp());
          const Eigen::Isometry3d X = msgs::ToEigen(odom.pose().pose());
          pose.p_virtual_base = X.translation();
          pose.q_virtual_base = Eigen::Quaterniond(X.linear());
          pose.v_virtual_base = X.linear() * msgs::ToEigen(odom.twist().twist().linear());
          pose.w_virtual_base = X.linear() * msgs::ToEigen(odom.twist().twist().angular());
          OnEgoPose(pose);
        }));
  }
}

void VirtualWorldNode::Impl::OnEgoPose(const PoseSample& sample) {
  {
    std::lock_guard<std::mutex> lock(pose_mutex);
    const PushResult result = poses.Push(sample);
    if (result != PushResult::kAccepted) node.GetCounter("ego_pose rejected").fetch_add(1);
  }
  // The first pose starts the scenario at once: a sim holding its clock until the driver is
  // ready gives the tick timer no later time to do it at.
  bool waiting = false;
  {
    std::lock_guard<std::mutex> lock(world_mutex);
    waiting = world.status().phase == ScenarioPhase::kWaitingForEgo;
  }
  if (waiting && sample.t_ns > 0) Tick(sample.t_ns);
}

std::optional<Eigen::Isometry3d> VirtualWorldNode::Impl::EgoPoseAt(std::int64_t t_ns) {
  std::lock_guard<std::mutex> lock(pose_mutex);
  const PoseLookup lookup = poses.At(t_ns);
  if (!lookup.pose) return std::nullopt;
  return lookup.pose->X_virtual_base();
}

void VirtualWorldNode::Impl::Tick(std::int64_t t_ns) {
  std::optional<PoseSample> ego;
  {
    std::lock_guard<std::mutex> lock(pose_mutex);
    const PoseLookup lookup = poses.At(t_ns);
    ego = lookup.pose;
    if (!ego && lookup.status != PoseStatus::kEmpty) stale_poses.fetch_add(1);
  }
  std::lock_guard<std::mutex> lock(world_mutex);
  if (world.status().phase == ScenarioPhase::kFinished) return;
  // The first pose starts the scenario from the pose callback (OnEgoPose) and the timer may
  // tick at the same instant: one Step per instant.
  if (last_tick_ns && t_ns <= *last_tick_ns) return;
  const StepResult step = world.Step(t_ns, ego);
  if (step.phase != ScenarioPhase::kWaitingForEgo && ego) {
    vehicle::VehicleState ego_state = PlanarStateOf(*ego);
    ego_state.t = world.status().time_s;
    monitor.Update(world.status().time_s, ego_state, world.runner());
  }
  if (step.phase == ScenarioPhase::kFinished && !outcome) outcome = monitor.Outcome(min_progress_m);
  if (step.phase != ScenarioPhase::kWaitingForEgo) last_tick_ns = t_ns;
  PublishTick(t_ns, step);
}

void VirtualWorldNode::Impl::RepublishState() {
  std::lock_guard<std::mutex> lock(world_mutex);
  if (!last_tick_ns || world.status().phase != ScenarioPhase::kRunning) return;
  PublishTick(*last_tick_ns, StepResult{});
}

void VirtualWorldNode::Impl::PublishTick(std::int64_t t_ns, const StepResult& step) {
  const ScenarioStatus& status = world.status();
  svr_msgs::msg::ObstacleArray obstacle_array;
  obstacle_array.header(MakeHeader(t_ns, frames::kVirtualWorld));
  for (const Obstacle& obstacle : world.obstacles()) {
    svr_msgs::msg::Obstacle message;
    message.id(obstacle.id);
    message.instance(obstacle.instance);
    message.kind(obstacle.kind == scenario::AgentSpec::Kind::kPedestrian ? svr_msgs::msg::Obstacle_Constants::KIND_PEDESTRIAN
                                                                         : svr_msgs::msg::Obstacle_Constants::KIND_VEHICLE);
    message.pose(msgs::ToPoseMsg(obstacle.X_virtual_obstacle));
    message.size(msgs::ToVector3Msg(obstacle.size));
    message.velocity(msgs::ToVector3Msg(obstacle.velocity_virtual));
    message.distance_to_ego(obstacle.ego_distance_m);
    message.time_to_collision(obstacle.time_to_collision_s);
    obstacle_array.obstacles().push_back(message);
  }
  obstacles->Publish(obstacle_array);

  svr_msgs::msg::TrafficLightArray light_array;
  light_array.header(MakeHeader(t_ns, frames::kVirtualWorld));
  for (const TrafficLightStatus& light : world.TrafficLights()) {
    svr_msgs::msg::TrafficLight message;
    message.id(light.id);
    message.stop_line(light.stop_line);
    message.state(LightStateValue(light.state));
    message.time_to_change(static_cast<float>(light.time_to_change_s));
    light_array.lights().push_back(message);
  }
  lights->Publish(light_array);

  for (const CollisionEvent& contact : step.new_collisions) {
    svr_msgs::msg::CollisionEvent message;
    message.header(MakeHeader(contact.t_ns, frames::kVirtualWorld));
    message.first("ego");
    message.other(contact.other);
    message.position(msgs::ToPointMsg(Eigen::Vector3d(contact.position_virtual.x(), contact.position_virtual.y(), 0)));
    message.min_time_to_collision(contact.min_ttc_before_s);
    collisions->Publish(message);
    spdlog::warn("collision of the ego with {} at t = {:.2f} s (min time-to-collision before it {:.2f} s)",
                 contact.other, contact.time_s, contact.min_ttc_before_s);
  }
  for (const FiredEvent& event : step.new_events) spdlog::info("t = {:.2f} s: event {}", event.time_s, event.id);

  svr_msgs::msg::ScenarioState message;
  message.header(MakeHeader(t_ns, frames::kVirtualWorld));
  message.scenario(world.scenario().name);
  message.world(world.twin().name);
  switch (status.phase) {
    case ScenarioPhase::kWaitingForEgo:
      message.phase(svr_msgs::msg::ScenarioState_Constants::PHASE_WAITING_FOR_EGO);
      break;
    case ScenarioPhase::kRunning:
      message.phase(svr_msgs::msg::ScenarioState_Constants::PHASE_RUNNING);
      break;
    case ScenarioPhase::kFinished:
      message.phase(svr_msgs::msg::ScenarioState_Constants::PHASE_FINISHED);
      break;
  }
  message.scenario_time(status.time_s);
  message.duration(status.duration_s);
  for (const FiredEvent& event : status.fired_events) {
    message.fired_events().push_back(event.id);
    message.fired_times().push_back(event.time_s);
  }
  const scenario::EpisodeOutcome now = monitor.Outcome(min_progress_m);
  message.collisions(static_cast<std::uint32_t>(now.collisions));
  message.road_exits(static_cast<std::uint32_t>(now.road_exits));
  message.missed_turns(static_cast<std::uint32_t>(now.missed_turns));
  message.distance_driven(now.distance_m);
  message.route_progress(now.progress_m);
  message.min_time_to_collision(now.min_ttc_s);
  if (outcome) {
    message.outcome(outcome->passed ? svr_msgs::msg::ScenarioState_Constants::OUTCOME_PASSED
                                    : svr_msgs::msg::ScenarioState_Constants::OUTCOME_FAILED);
    message.message(outcome->reason);
  } else {
    message.outcome(svr_msgs::msg::ScenarioState_Constants::OUTCOME_PENDING);
  }
  state->Publish(message);

  if (status.phase == ScenarioPhase::kRunning && status.time_s >= next_progress_log_s) {
    next_progress_log_s = status.time_s + config.progress_period_s;
    spdlog::info("scenario {}: t = {:5.1f} / {:.0f} s, driven {:.2f} m, collisions {}, road exits {}, min TTC {}",
                 world.scenario().name, status.time_s, status.duration_s, now.distance_m, now.collisions,
                 now.road_exits, FormatSeconds(now.min_ttc_s));
  }
  if (outcome && !finished) {
    finished = true;
    spdlog::info("scenario {} finished: {}{}", world.scenario().name, outcome->passed ? "passed" : "FAILED",
                 outcome->reason.empty() ? "" : " (" + outcome->reason + ")");
  }
}

void VirtualWorldNode::Impl::RenderLoop() {
  if (config.publish_static_map) {
    // The static map first, once: colocation's drift term needs it, late joiners get it.
    std::lock_guard<std::mutex> lock(world_mutex);
    const StaticMap& map = world.StaticMapCloud();
    static_map->Publish(msgs::PositionsToPointCloud2(map.points, MakeHeader(node.Now(), frames::kVirtualWorld)));
    spdlog::info("static map: {} points from {} viewpoints{}", map.points.size(), map.viewpoints,
                 map.capped ? " (capped)" : "");
  }
  while (true) {
    std::optional<std::int64_t> lidar_ns;
    std::optional<std::int64_t> camera_ns;
    {
      std::unique_lock<std::mutex> lock(render_mutex);
      render_wake.wait(lock, [&] { return render_stop || pending_lidar_ns || pending_camera_ns; });
      if (render_stop) return;
      std::swap(lidar_ns, pending_lidar_ns);
      std::swap(camera_ns, pending_camera_ns);
    }
    if (lidar_ns) {
      const std::optional<Eigen::Isometry3d> X = EgoPoseAt(*lidar_ns);
      if (!X) {
        stale_poses.fetch_add(1);
      } else {
        std::lock_guard<std::mutex> lock(world_mutex);
        const LidarRender render = world.RenderLidar(*lidar_ns, [this, &X](std::int64_t t_ns) {
          const std::optional<Eigen::Isometry3d> at = EgoPoseAt(t_ns);
          return at ? *at : *X;
        });
        lidar->Publish(msgs::ToPointCloud2(render.points, MakeHeader(render.stamp_ns, frames::kLidar)));
        lidar_pose->Publish(PoseStampedOf(render.stamp_ns, render.X_virtual_base));
        lidar_renders.fetch_add(1);
      }
    }
    if (camera_ns) {
      const std::optional<Eigen::Isometry3d> X = EgoPoseAt(*camera_ns);
      if (!X) {
        stale_poses.fetch_add(1);
      } else {
        std::lock_guard<std::mutex> lock(world_mutex);
        const CameraRender render = world.RenderCamera(*camera_ns, *X);
        const std_msgs::msg::Header header = MakeHeader(render.stamp_ns, frames::kCamera);
        camera_rgb->Publish(msgs::ToImageMsg(render.rgb, "rgb8", header));
        camera_depth->Publish(msgs::ToImageMsg(render.depth, "32FC1", header));
        camera_instances->Publish(msgs::ToImageMsg(render.instances, "16UC1", header));
        camera_pose->Publish(PoseStampedOf(render.stamp_ns, render.X_virtual_base));
        camera_renders.fetch_add(1);
      }
    }
  }
}

ScenarioSummary VirtualWorldNode::Impl::Summary() const {
  std::lock_guard<std::mutex> lock(world_mutex);
  ScenarioSummary summary;
  summary.scenario = world.scenario().name;
  summary.world = world.twin().name;
  const scenario::EpisodeOutcome result = outcome ? *outcome : monitor.Outcome(min_progress_m);
  summary.finished = outcome.has_value();
  summary.passed = summary.finished && result.passed;
  summary.scenario_time_s = world.status().time_s;
  summary.start_stamp_ns = world.status().start_t_ns;
  summary.end_stamp_ns = world.status().start_t_ns + static_cast<std::int64_t>(std::llround(world.status().time_s * 1e9));
  summary.distance_m = result.distance_m;
  summary.route_progress_m = result.progress_m;
  summary.collisions = static_cast<std::uint32_t>(result.collisions);
  summary.road_exits = static_cast<std::uint32_t>(result.road_exits);
  summary.missed_turns = static_cast<std::uint32_t>(result.missed_turns);
  summary.junctions_passed = static_cast<std::uint32_t>(monitor.progress().junctions_passed());
  summary.min_time_to_collision_s = result.min_ttc_s;
  summary.message = summary.finished ? result.reason : "the scenario did not reach its end";
  summary.lidar_renders = lidar_renders.load();
  summary.camera_renders = camera_renders.load();
  summary.renders_skipped = renders_skipped.load();
  summary.stale_poses = stale_poses.load();
  return summary;
}

VirtualWorldNode::VirtualWorldNode(dds::Node& node, const VirtualWorldNodeConfig& config)
    : impl_(std::make_unique<Impl>(node, config)) {
  impl_->CreateEndpoints();
  spdlog::info("virtual world: scenario '{}' in '{}', {} agents, ego pose from {}", impl_->world.scenario().name,
               impl_->world.twin().name, impl_->world.scenario().agents.size(),
               config.ego_pose == EgoPoseSource::kPassthrough ? "passthrough (ground truth)" : "colocation");
}

VirtualWorldNode::~VirtualWorldNode() = default;

void VirtualWorldNode::Run(const std::atomic<bool>& stop) {
  std::thread renderer([this] { impl_->RenderLoop(); });
  {
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / impl_->config.world.tick_rate_hz));
    dds::PeriodicTimer ticker(impl_->node, "tick", period, [this](std::int64_t due_ns) { impl_->Tick(due_ns); });
    impl_->node.SetHealth(dds::Health::kOk, "");
    std::uint64_t ticks_seen = ticker.ticks();
    auto last_tick_wall = std::chrono::steady_clock::now();
    while (!stop && !(impl_->config.exit_when_finished && impl_->finished)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      // While the sim holds its clock (waiting for the driver's first command) no tick comes:
      // repeat the latest state so that readers that matched late still get obstacles.
      if (ticker.ticks() != ticks_seen) {
        ticks_seen = ticker.ticks();
        last_tick_wall = std::chrono::steady_clock::now();
      } else if (std::chrono::steady_clock::now() - last_tick_wall > std::chrono::milliseconds(100)) {
        impl_->RepublishState();
        last_tick_wall = std::chrono::steady_clock::now();
      }
    }
  }
  // Let the last reliable scenario state reach its readers before the writer goes away.
  if (impl_->finished) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    std::lock_guard<std::mutex> lock(impl_->render_mutex);
    impl_->render_stop = true;
  }
  impl_->render_wake.notify_one();
  renderer.join();
}

ScenarioSummary VirtualWorldNode::Summary() const { return impl_->Summary(); }

}  // namespace svr::virtual_world
