#include "virtual_world_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "conversions.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/log_throttle.h"
#include "svr/base/time.h"
#include "svr/dds/timer.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"
#include "svr/virtual_world/passthrough_feed.h"
#include "svr/virtual_world/pose_buffer.h"
#include "svr/virtual_world/render_requests.h"
#include "svr/virtual_world/scenario_session.h"
#include "svr/virtual_world/virtual_world.h"
#include "svr_msgs/msg/CollisionEvent.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/ScenarioState.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::virtual_world {

namespace topics = dds::topics;
namespace frames = dds::frames;
using msgs::MakeHeader;

namespace {

/// History depth of the odometry topics in and out.
constexpr int kOdomDepth = 50;
/// History depth of the collisions: contacts are few and each one counts for a late reader.
constexpr int kCollisionsDepth = 100;
/// How often Run() checks for the stop and finished flags and for a held clock.
constexpr auto kRunPollPeriod = std::chrono::milliseconds(20);
/// No tick for this long means the sim holds its clock: repeat the latest state.
constexpr auto kRepublishAfterNoTick = std::chrono::milliseconds(100);
/// Time for the last reliable scenario state to reach its readers before the writer goes.
constexpr auto kFinalStateLinger = std::chrono::milliseconds(300);

}  // namespace

struct VirtualWorldNode::Impl {
  dds::Node& node;
  VirtualWorldNodeConfig config;

  // The session and everything that reads it: one mutex (VirtualWorld is single-threaded).
  mutable std::mutex world_mutex;
  ScenarioSession session;

  PoseBuffer poses;            // thread-safe
  PassthroughFeed passthrough;  // thread-safe
  std::atomic<std::uint64_t> stale_poses{0};

  RenderRequests renders;
  std::atomic<std::uint64_t> lidar_renders{0};
  std::atomic<std::uint64_t> camera_renders{0};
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
      : node(n), config(c), session(c.world, c.min_progress_m, c.progress_period_s), poses(c.world.pose_buffer) {}

  void CreateEndpoints();
  // Advertise and Subscribe use the topic's QoS, its history depth replaced if given.
  template <typename Msg>
  void Advertise(std::unique_ptr<dds::Publisher<Msg>>& publisher, const char* topic, std::optional<int> depth = {}) {
    publisher = node.CreatePublisher<Msg>(topic, depth ? dds::QosOf(topic).WithDepth(*depth) : dds::QosOf(topic));
  }
  template <typename Msg, typename Callback>
  void Subscribe(const char* topic, Callback on_message, std::optional<int> depth = {}) {
    subscriptions.push_back(node.CreateSubscription<Msg>(
        topic, depth ? dds::QosOf(topic).WithDepth(*depth) : dds::QosOf(topic),
        [on_message](const Msg& msg, const dds::MessageInfo&) { on_message(msg); }));
  }
  void OnGroundTruth(const nav_msgs::msg::Odometry& odom);
  void OnEgoPose(const PoseSample& sample);
  void Tick(std::int64_t t_ns);
  void PublishTick(std::int64_t t_ns, const StepResult& step);
  void RepublishState();
  void RenderLoop();
  void RenderLidar(std::int64_t t_ns);
  void RenderCamera(std::int64_t t_ns);
  /// The ego's pose for a render at @p t_ns; none (counted stale) if no pose is current.
  std::optional<Eigen::Isometry3d> EgoPoseForRender(std::int64_t t_ns);
};

void VirtualWorldNode::Impl::CreateEndpoints() {
  Advertise(obstacles, topics::kVirtualObstacles);
  Advertise(lights, topics::kVirtualTrafficLights);
  Advertise(collisions, topics::kVirtualCollisions, kCollisionsDepth);
  Advertise(state, topics::kScenarioState);
  Advertise(static_map, topics::kVirtualStaticMap);
  if (config.render_lidar) {
    Advertise(lidar, topics::kVirtualLidar);
    Advertise(lidar_pose, topics::kVirtualLidarPose);
    Subscribe<sensor_msgs::msg::PointCloud2>(topics::kRealLidar, [this](const sensor_msgs::msg::PointCloud2& cloud) {
      renders.Request(RenderRequests::Sensor::kLidar, msgs::ToNanoseconds(cloud.header().stamp()));
    });
  }
  if (config.render_camera) {
    Advertise(camera_rgb, topics::kVirtualCameraImage);
    Advertise(camera_depth, topics::kVirtualCameraDepth);
    Advertise(camera_instances, topics::kVirtualCameraInstances);
    Advertise(camera_pose, topics::kVirtualCameraPose);
    Advertise(camera_info, topics::kVirtualCameraInfo);
    camera_info->Publish(msgs::ToCameraInfoMsg(config.world.VirtualCamera(), MakeHeader(node.Now(), frames::kCamera)));
    Subscribe<sensor_msgs::msg::Image>(topics::kRealCameraImage, [this](const sensor_msgs::msg::Image& image) {
      renders.Request(RenderRequests::Sensor::kCamera, msgs::ToNanoseconds(image.header().stamp()));
    });
  }

  if (config.ego_pose == EgoPoseSource::kPassthrough) {
    Advertise(virtual_odom, topics::kVirtualOdom, kOdomDepth);
    if (!config.calibration_from_ground_truth) passthrough.Calibrate(config.world.passthrough);
    if (config.calibration_from_ground_truth) {
      Subscribe<geometry_msgs::msg::TransformStamped>(
          topics::kSimVirtualFromReal, [this](const geometry_msgs::msg::TransformStamped& offset) {
            PassthroughConfig calibrated = config.world.passthrough;
            calibrated.X_virtual_physical = msgs::ToEigen(offset.transform());
            if (passthrough.Calibrate(calibrated)) spdlog::info("passthrough colocation: calibration from the sim's ground truth");
          });
    }
    Subscribe<nav_msgs::msg::Odometry>(
        topics::kSimGroundTruthOdom, [this](const nav_msgs::msg::Odometry& odom) { OnGroundTruth(odom); }, kOdomDepth);
  } else {
    Subscribe<nav_msgs::msg::Odometry>(
        topics::kVirtualOdom, [this](const nav_msgs::msg::Odometry& odom) { OnEgoPose(PoseSampleFromOdometry(odom)); },
        kOdomDepth);
  }
}

void VirtualWorldNode::Impl::OnGroundTruth(const nav_msgs::msg::Odometry& odom) {
  if (node.RejectFromTheFuture("ground_truth", msgs::ToNanoseconds(odom.header().stamp()))) return;
  const FeedOutcome fed = passthrough.Push(PhysicalPoseSampleFromOdometry(odom));
  if (fed.result == FeedResult::kRepeatedOrOld) node.GetCounter("ground_truth repeated_or_old").fetch_add(1);
  if (fed.result == FeedResult::kImplausible) {
    const std::uint64_t count = node.GetCounter("ground_truth implausible").fetch_add(1) + 1;
    if (base::WorthALogLine(count)) {
      spdlog::warn("ground truth stamped {} ns dropped: non-finite or beyond {} m or {} m/s: {} so far",
                   msgs::ToNanoseconds(odom.header().stamp()), kMaxPoseCoordinateM, kMaxPoseRate, count);
    }
  }
  for (const PoseSample& pose : fed.released) {
    OnEgoPose(pose);
    virtual_odom->Publish(ToOdometryMsg(pose, MakeHeader(pose.t_ns, frames::kVirtualWorld), frames::kBase));
  }
}

void VirtualWorldNode::Impl::OnEgoPose(const PoseSample& sample) {
  // Adopted, a pose from the future would make every later one look out of order.
  if (node.RejectFromTheFuture("ego_pose", sample.t_ns)) return;
  if (const PushResult pushed = poses.Push(sample); pushed != PushResult::kAccepted) {
    const std::uint64_t count = node.GetCounter("ego_pose rejected").fetch_add(1) + 1;
    if (base::WorthALogLine(count)) {
      spdlog::warn("ego pose stamped {} ns rejected ({}): {} so far", sample.t_ns, ToString(pushed), count);
    }
  }
  // The first pose starts the scenario at once: a sim holding its clock until the driver is
  // ready gives the tick timer no later time to do it at.
  bool waiting = false;
  {
    std::lock_guard<std::mutex> lock(world_mutex);
    waiting = session.world().status().phase == ScenarioPhase::kWaitingForEgo;
  }
  if (waiting && sample.t_ns > 0) Tick(sample.t_ns);
}

std::optional<Eigen::Isometry3d> VirtualWorldNode::Impl::EgoPoseForRender(std::int64_t t_ns) {
  std::optional<Eigen::Isometry3d> X = poses.X_virtual_base_at(t_ns);
  if (!X) stale_poses.fetch_add(1);
  return X;
}

void VirtualWorldNode::Impl::Tick(std::int64_t t_ns) {
  const PoseLookup lookup = poses.At(t_ns);
  if (!lookup.pose && lookup.status != PoseStatus::kEmpty) stale_poses.fetch_add(1);
  std::lock_guard<std::mutex> lock(world_mutex);
  const std::optional<StepResult> step = session.Tick(t_ns, lookup.pose);
  if (step) PublishTick(t_ns, *step);
}

void VirtualWorldNode::Impl::RepublishState() {
  std::lock_guard<std::mutex> lock(world_mutex);
  if (!session.last_tick_ns() || session.world().status().phase != ScenarioPhase::kRunning) return;
  PublishTick(*session.last_tick_ns(), StepResult{});
}

void VirtualWorldNode::Impl::PublishTick(std::int64_t t_ns, const StepResult& step) {
  const VirtualWorld& world = session.world();
  const ScenarioStatus& status = world.status();
  const std_msgs::msg::Header header = MakeHeader(t_ns, frames::kVirtualWorld);
  obstacles->Publish(ToObstacleArrayMsg(world.obstacles(), header));
  lights->Publish(ToTrafficLightArrayMsg(world.TrafficLights(), header));
  for (const CollisionEvent& contact : step.new_collisions) {
    collisions->Publish(ToCollisionEventMsg(contact, MakeHeader(contact.t_ns, frames::kVirtualWorld)));
    spdlog::warn("{}", DescribeCollision(contact));
  }
  for (const FiredEvent& event : step.new_events) spdlog::info("t = {:.2f} s: event {}", event.time_s, event.id);

  const std::optional<scenario::EpisodeOutcome>& outcome = session.final_outcome();
  state->Publish(ToScenarioStateMsg(world.scenario().name, world.twin().name, status, session.CurrentOutcome(),
                                    outcome, header));
  if (session.TakeProgressLine()) spdlog::info("{}", DescribeProgress(session));
  if (outcome && !finished) {
    finished = true;
    spdlog::info("{}", DescribeFinish(world.scenario().name, *outcome));
  }
}

void VirtualWorldNode::Impl::RenderLoop() {
  if (config.publish_static_map) {
    // The static map first, once: colocation's drift term needs it, late joiners get it.
    std::lock_guard<std::mutex> lock(world_mutex);
    const StaticMap& map = session.world().StaticMapCloud();
    static_map->Publish(msgs::PositionsToPointCloud2(map.points, MakeHeader(node.Now(), frames::kVirtualWorld)));
    spdlog::info("static map: {} points from {} viewpoints{}", map.points.size(), map.viewpoints,
                 map.capped ? " (capped)" : "");
  }
  while (const std::optional<RenderRequests::Batch> batch = renders.Wait()) {
    if (batch->lidar_ns) RenderLidar(*batch->lidar_ns);
    if (batch->camera_ns) RenderCamera(*batch->camera_ns);
  }
}

void VirtualWorldNode::Impl::RenderLidar(std::int64_t t_ns) {
  const std::optional<Eigen::Isometry3d> X = EgoPoseForRender(t_ns);
  if (!X) return;
  std::lock_guard<std::mutex> lock(world_mutex);
  const LidarRender render = session.world().RenderLidar(t_ns, [this, &X](std::int64_t at_ns) {
    const std::optional<Eigen::Isometry3d> at = poses.X_virtual_base_at(at_ns);
    return at ? *at : *X;
  });
  lidar->Publish(msgs::ToPointCloud2(render.points, MakeHeader(render.stamp_ns, frames::kLidar)));
  lidar_pose->Publish(ToPoseStampedMsg(render.X_virtual_base, MakeHeader(render.stamp_ns, frames::kVirtualWorld)));
  lidar_renders.fetch_add(1);
}

void VirtualWorldNode::Impl::RenderCamera(std::int64_t t_ns) {
  const std::optional<Eigen::Isometry3d> X = EgoPoseForRender(t_ns);
  if (!X) return;
  std::lock_guard<std::mutex> lock(world_mutex);
  const CameraRender render = session.world().RenderCamera(t_ns, *X);
  const std_msgs::msg::Header header = MakeHeader(render.stamp_ns, frames::kCamera);
  camera_rgb->Publish(msgs::ToImageMsg(render.rgb, "rgb8", header));
  camera_depth->Publish(msgs::ToImageMsg(render.depth, "32FC1", header));
  camera_instances->Publish(msgs::ToImageMsg(render.instances, "16UC1", header));
  camera_pose->Publish(ToPoseStampedMsg(render.X_virtual_base, MakeHeader(render.stamp_ns, frames::kVirtualWorld)));
  camera_renders.fetch_add(1);
}

VirtualWorldNode::VirtualWorldNode(dds::Node& node, const VirtualWorldNodeConfig& config)
    : impl_(std::make_unique<Impl>(node, config)) {
  impl_->CreateEndpoints();
  const VirtualWorld& world = impl_->session.world();
  spdlog::info("virtual world: scenario '{}' in '{}', {} agents, ego pose from {}", world.scenario().name,
               world.twin().name, world.scenario().agents.size(),
               config.ego_pose == EgoPoseSource::kPassthrough ? "passthrough (ground truth)" : "colocation");
}

VirtualWorldNode::~VirtualWorldNode() = default;

void VirtualWorldNode::Run(const std::atomic<bool>& stop) {
  std::thread renderer([this] { impl_->RenderLoop(); });
  {
    const auto period = std::chrono::nanoseconds(SecondsToNs(1.0 / impl_->config.world.tick_rate_hz));
    dds::PeriodicTimer ticker(impl_->node, "tick", period, [this](std::int64_t due_ns) { impl_->Tick(due_ns); });
    impl_->node.SetHealth(dds::Health::kOk, "");
    // While the sim holds its clock (waiting for the driver's first command) no tick comes:
    // the latest state is repeated so that readers that matched late still get obstacles.
    HeldClockDetector held_clock(std::chrono::nanoseconds(kRepublishAfterNoTick).count());
    while (!stop && !(impl_->config.exit_when_finished && impl_->finished)) {
      std::this_thread::sleep_for(kRunPollPeriod);
      if (held_clock.Held(ticker.ticks(), SteadyNowNs())) impl_->RepublishState();
    }
  }
  if (impl_->finished) std::this_thread::sleep_for(kFinalStateLinger);
  impl_->renders.Stop();
  renderer.join();
}

ScenarioSummary VirtualWorldNode::Summary() const {
  std::lock_guard<std::mutex> lock(impl_->world_mutex);
  return SummarizeScenario(impl_->session, {impl_->lidar_renders.load(), impl_->camera_renders.load(),
                                            impl_->renders.superseded(), impl_->stale_poses.load()});
}

}  // namespace svr::virtual_world
