#include "colocation_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "conversions.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/colocation/virtual_scan_pairer.h"
#include "svr/colocation/vr_matching.h"
#include "svr/dds/topics.h"
#include "svr/geometry/so3.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"
#include "svr/scenario/scenario.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world_loader.h"
#include "svr_msgs/msg/ColocationStatus.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace svr::colocation {

namespace topics = dds::topics;
namespace frames = dds::frames;

namespace {

constexpr auto kProgressLogPeriod = std::chrono::seconds(5);
constexpr auto kStopPollPeriod = std::chrono::milliseconds(100);

}  // namespace

struct ColocationNode::Impl {
  dds::Node& node;
  ColocationNodeConfig config;

  mutable std::mutex mutex;  // guards colocation and everything below it
  Colocation colocation;
  VirtualScanPairer virtual_scans;
  ColocationRunRecorder recorder;

  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> real_odom;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> virtual_odom;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::ColocationStatus>> status;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::TransformStamped>> virtual_from_real;
  std::unique_ptr<dds::Publisher<tf2_msgs::msg::TFMessage>> tf;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;

  Impl(dds::Node& n, const ColocationNodeConfig& c) : node(n), config(c), colocation(WithInitialPose(c)) {}

  static ColocationConfig WithInitialPose(const ColocationNodeConfig& c) {
    ColocationConfig config = c.colocation;
    if (c.initial_pose_from_scenario) {
      // The robot is placed at the scenario's start; where that is in the twin is the
      // offline calibration the drift term refines.
      const auto [world_path, physical_path] = scenario::ScenarioWorldPaths(c.scenario_path);
      (void)physical_path;
      const world::World twin = world::LoadWorld(world_path);
      const scenario::Scenario scenario = scenario::LoadScenario(c.scenario_path, twin);
      const vehicle::VehicleParams params;
      config.initial_X_virtual_base =
          vehicle::Pose3(scenario::ScenarioRunner::InitialEgoState(scenario, twin, params), 0.0);
    }
    return config;
  }

  void CreateEndpoints();
  void OnImu(const sensor_msgs::msg::Imu& imu);
  void OnLidar(const sensor_msgs::msg::PointCloud2& cloud);
  void OnStaticMap(const sensor_msgs::msg::PointCloud2& cloud);
  void OnVirtualScan(const std::optional<VirtualScan>& scan);  // with mutex held
  void PublishPose(const PoseOutput& pose);
  void PublishReports();  // with mutex held
};

void ColocationNode::Impl::CreateEndpoints() {
  real_odom = node.CreatePublisher<nav_msgs::msg::Odometry>(topics::kRealOdom, dds::QosOf(topics::kRealOdom).WithDepth(50));
  virtual_odom = node.CreatePublisher<nav_msgs::msg::Odometry>(topics::kVirtualOdom,
                                                              dds::QosOf(topics::kVirtualOdom).WithDepth(50));
  status = node.CreatePublisher<svr_msgs::msg::ColocationStatus>(topics::kColocationStatus,
                                                                dds::QosOf(topics::kColocationStatus).WithDepth(20));
  virtual_from_real = node.CreatePublisher<geometry_msgs::msg::TransformStamped>(
      topics::kVirtualFromReal, dds::QosOf(topics::kVirtualFromReal));
  tf = node.CreatePublisher<tf2_msgs::msg::TFMessage>(topics::kTf, dds::QosOf(topics::kTf));

  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Imu>(
      topics::kRealImu, dds::QosOf(topics::kRealImu).WithDepth(100),
      [this](const sensor_msgs::msg::Imu& imu, const dds::MessageInfo&) { OnImu(imu); }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      topics::kRealLidar, dds::QosOf(topics::kRealLidar),
      [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) { OnLidar(cloud); }));
  subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
      topics::kRealWheelOdom, dds::QosOf(topics::kRealWheelOdom),
      [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        colocation.AddWheelSpeed(msgs::ToNanoseconds(odom.header().stamp()), ForwardSpeedOf(odom));
      }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      topics::kVirtualStaticMap, dds::QosOf(topics::kVirtualStaticMap),
      [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) { OnStaticMap(cloud); }));
  subscriptions.push_back(node.CreateSubscription<geometry_msgs::msg::PoseStamped>(
      topics::kVirtualLidarPose, dds::QosOf(topics::kVirtualLidarPose).WithDepth(10),
      [this](const geometry_msgs::msg::PoseStamped& pose, const dds::MessageInfo&) {
        const std::int64_t stamp = msgs::ToNanoseconds(pose.header().stamp());
        const Eigen::Isometry3d X_virtual_base = msgs::ToEigen(pose.pose());
        std::lock_guard<std::mutex> lock(mutex);
        OnVirtualScan(virtual_scans.AddPose(stamp, X_virtual_base));
      }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      topics::kVirtualLidar, dds::QosOf(topics::kVirtualLidar),
      [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) {
        msgs::LidarScan scan;
        try {
          scan = msgs::FromPointCloud2(cloud);
        } catch (const std::exception&) {
          node.GetCounter("virtual_scan malformed").fetch_add(1);
          return;
        }
        const std::int64_t stamp = msgs::ToNanoseconds(cloud.header().stamp());
        std::lock_guard<std::mutex> lock(mutex);
        OnVirtualScan(virtual_scans.AddCloud(stamp, std::move(scan.points)));
      }));
}

void ColocationNode::Impl::OnStaticMap(const sensor_msgs::msg::PointCloud2& cloud) {
  std::vector<Eigen::Vector3d> points;
  try {
    points = StaticMapPointsFromPointCloud2(cloud);
  } catch (const std::exception& e) {
    node.GetCounter("static_map rejected").fetch_add(1);
    spdlog::warn("static map rejected: {}", e.what());
    return;
  }
  spdlog::info("virtual static map: {} points", points.size());
  Colocation::StaticVirtualMap map = Colocation::BuildStaticVirtualMap(colocation.config(), points);
  std::lock_guard<std::mutex> lock(mutex);
  colocation.SetStaticVirtualMap(std::move(map));
}

void ColocationNode::Impl::OnVirtualScan(const std::optional<VirtualScan>& scan) {
  if (!scan) return;
  colocation.AddVirtualScan(scan->stamp_ns, VirtualLidarPose(colocation.config(), scan->X_virtual_base), scan->points);
  if (const std::vector<LidarPoint>* real = colocation.RecentScan(scan->stamp_ns)) {
    recorder.CountVrMatching(MeasureVrMatching(*real, scan->points));
  }
}

void ColocationNode::Impl::OnImu(const sensor_msgs::msg::Imu& imu) {
  const ImuReading reading = ToImuReading(imu);
  if (node.RejectFromTheFuture("imu", reading.t_ns)) return;
  std::optional<PoseOutput> pose;
  {
    std::lock_guard<std::mutex> lock(mutex);
    recorder.CountImu();
    const std::uint64_t reinitialisations = colocation.counters().reinitialisations;
    pose = colocation.AddImu(reading);
    if (colocation.counters().reinitialisations != reinitialisations) {
      spdlog::warn("colocation re-initialises: {}", colocation.last_reinitialisation());
    }
    PublishReports();
  }
  if (pose && config.publish_at_imu_rate) PublishPose(*pose);
}

void ColocationNode::Impl::OnLidar(const sensor_msgs::msg::PointCloud2& cloud) {
  msgs::LidarScan scan;
  try {
    scan = msgs::FromPointCloud2(cloud);
  } catch (const std::exception& e) {
    node.GetCounter("scan malformed").fetch_add(1);
    spdlog::warn("real scan rejected: {}", e.what());
    return;
  }
  if (node.RejectFromTheFuture("scan", msgs::ToNanoseconds(cloud.header().stamp()))) return;
  if (scan.skipped_non_finite > 0) node.GetCounter("points non_finite").fetch_add(scan.skipped_non_finite);
  if (!scan.has_time) node.GetCounter("scan without point times").fetch_add(1);
  std::lock_guard<std::mutex> lock(mutex);
  colocation.AddScan(msgs::ToNanoseconds(cloud.header().stamp()), scan.points);
  PublishReports();
}

void ColocationNode::Impl::PublishPose(const PoseOutput& pose) {
  real_odom->Publish(ToRealOdometryMsg(pose));
  virtual_odom->Publish(ToVirtualOdometryMsg(pose));
}

void ColocationNode::Impl::PublishReports() {
  for (const ScanReport& report : colocation.TakeScanReports()) {
    if (!recorder.CountScanReport(report)) continue;
    const LisFilter& filter = colocation.filter();
    status->Publish(ToColocationStatusMsg(report, config.method, colocation.counters(), filter,
                                          recorder.last_vr_matching()));
    if (report.pose) {
      const std::int64_t t = report.end_ns;
      virtual_from_real->Publish(ToTransformStampedMsg(t, frames::kVirtualWorld, frames::kOdom, filter.X_virtual_odom()));
      tf->Publish(ToTfMsg(t, filter.X_virtual_odom(), report.pose->X_odom_base));
      if (!config.publish_at_imu_rate) PublishPose(*report.pose);
    }
  }
}

ColocationNode::ColocationNode(dds::Node& node, const ColocationNodeConfig& config)
    : impl_(std::make_unique<Impl>(node, config)) {
  impl_->CreateEndpoints();
  spdlog::info("colocation: method {}, poses {}, initial virtual pose ({:.2f}, {:.2f}, yaw {:.1f} deg)", config.method,
               config.publish_at_imu_rate ? "at IMU rate" : "at scan updates",
               impl_->colocation.config().initial_X_virtual_base.translation().x(),
               impl_->colocation.config().initial_X_virtual_base.translation().y(),
               geometry::YawOf(impl_->colocation.config().initial_X_virtual_base.linear()) * 180 / M_PI);
}

ColocationNode::~ColocationNode() = default;

void ColocationNode::Run(const std::atomic<bool>& stop) {
  auto next_log = std::chrono::steady_clock::now() + kProgressLogPeriod;
  while (!stop) {
    std::this_thread::sleep_for(kStopPollPeriod);
    if (std::chrono::steady_clock::now() < next_log) continue;
    next_log += kProgressLogPeriod;
    const ColocationRunStats s = Stats();
    spdlog::info("colocation: {} | imu {} | scans processed {} skipped {} | VR matching {:.1f} cm over {} scans",
                 s.status.empty() ? "waiting for data" : s.status, s.imu, s.scans_processed, s.scans_skipped,
                 100 * s.mean_vr_matching_error_m, s.virtual_scans_matched);
  }
}

ColocationRunStats ColocationNode::Stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->recorder.Snapshot(impl_->colocation.status());
}

}  // namespace svr::colocation
