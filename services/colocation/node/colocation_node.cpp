#include "colocation_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "geometry_msgs/msg/PoseStamped.h"
#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/colocation/vr_matching.h"
#include "svr/dds/topics.h"
#include "svr/geometry/so3.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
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
using msgs::MakeHeader;

namespace {

constexpr std::size_t kVirtualPosesKept = 50;

std::uint8_t StateCode(FilterStatus status) {
  switch (status) {
    case FilterStatus::kInitialising:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_INITIALISING;
    case FilterStatus::kTracking:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_TRACKING;
    case FilterStatus::kLioOnly:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_LIO_ONLY;
    case FilterStatus::kLost:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_LOST;
  }
  return svr_msgs::msg::ColocationStatus_Constants::STATE_LOST;
}

geometry_msgs::msg::TransformStamped TransformOf(std::int64_t stamp_ns, const std::string& parent, const std::string& child,
                                                 const Eigen::Isometry3d& X_parent_child) {
  geometry_msgs::msg::TransformStamped transform;
  transform.header(MakeHeader(stamp_ns, parent));
  transform.child_frame_id(child);
  transform.transform(msgs::ToTransformMsg(X_parent_child));
  return transform;
}

}  // namespace

ColocationNodeConfig ColocationNodeConfig::FromConfig(const ConfigNode& root) {
  ColocationNodeConfig config;
  const std::optional<ConfigNode> colocation = root.OptionalChild("colocation");
  config.colocation = colocation ? ColocationConfig::FromConfig(*colocation) : ColocationConfig{};
  if (auto node = root.OptionalChild("node")) {
    config.method = node->Get<std::string>("method", config.method);
    if (config.method != "lis" && config.method != "lio" && config.method != "lio_gicp") {
      throw node->Error("method", "'" + config.method + "' is not a method: use lis, lio or lio_gicp");
    }
    config.publish_at_imu_rate = node->Get<bool>("publish_at_imu_rate", config.publish_at_imu_rate);
    const std::string initial = node->Get<std::string>("initial_pose", "scenario");
    if (initial != "scenario" && initial != "config") {
      throw node->Error("initial_pose", "'" + initial + "': use scenario or config");
    }
    config.initial_pose_from_scenario = initial == "scenario";
    std::string scenario = node->Get<std::string>("scenario", "");
    if (!scenario.empty() && std::filesystem::path(scenario).is_relative() && !root.Origin().empty()) {
      scenario = (std::filesystem::path(root.Origin()).parent_path() / scenario).lexically_normal().string();
    }
    config.scenario_path = scenario;
    if (config.initial_pose_from_scenario && config.scenario_path.empty()) {
      throw node->Error("scenario", "initial_pose: scenario needs the scenario file");
    }
  }
  root.RejectUnknownKeys();
  config.colocation.drift_term = config.method == "lis";
  if (config.method == "lio_gicp" && !config.colocation.map_alignment.enabled()) {
    config.colocation.map_alignment.method = "gicp";
  }
  if (config.method != "lio_gicp") config.colocation.map_alignment.method = "none";
  try {
    config.colocation.Validate();
  } catch (const std::invalid_argument& e) {
    throw root.Error("", e.what());
  }
  return config;
}

ColocationNodeConfig ColocationNodeConfig::LoadFile(const std::string& path) {
  return FromConfig(ConfigNode::LoadFile(path));
}

struct ColocationNode::Impl {
  dds::Node& node;
  ColocationNodeConfig config;

  mutable std::mutex mutex;  // guards colocation and everything below it
  Colocation colocation;
  std::map<std::int64_t, Eigen::Isometry3d> virtual_lidar_poses;  // by stamp, until their cloud comes
  std::map<std::int64_t, std::vector<LidarPoint>> virtual_clouds;  // by stamp, until their pose comes
  std::optional<VrMatchingError> last_vr;
  ColocationRunStats stats;
  double vr_sum_m = 0;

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
  void OnVirtualScan(std::int64_t stamp_ns);  // with mutex held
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
        colocation.AddWheelSpeed(msgs::ToNanoseconds(odom.header().stamp()), odom.twist().twist().linear().x());
      }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      topics::kVirtualStaticMap, dds::QosOf(topics::kVirtualStaticMap),
      [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) {
        std::vector<Eigen::Vector3d> points;
        try {
          for (const Eigen::Vector3f& p : msgs::PositionsFromPointCloud2(cloud)) points.push_back(p.cast<double>());
        } catch (const std::exception& e) {
          node.GetCounter("static_map rejected").fetch_add(1);
          spdlog::warn("static map rejected: {}", e.what());
          return;
        }
        spdlog::info("virtual static map: {} points", points.size());
        Colocation::StaticVirtualMap map = Colocation::BuildStaticVirtualMap(colocation.config(), points);
        std::lock_guard<std::mutex> lock(mutex);
        colocation.SetStaticVirtualMap(std::move(map));
      }));
  subscriptions.push_back(node.CreateSubscription<geometry_msgs::msg::PoseStamped>(
      topics::kVirtualLidarPose, dds::QosOf(topics::kVirtualLidarPose).WithDepth(10),
      [this](const geometry_msgs::msg::PoseStamped& pose, const dds::MessageInfo&) {
        const std::int64_t stamp = msgs::ToNanoseconds(pose.header().stamp());
        const Eigen::Isometry3d X_virtual_base = msgs::ToEigen(pose.pose());
        std::lock_guard<std::mutex> lock(mutex);
        virtual_lidar_poses[stamp] = X_virtual_base;
        while (virtual_lidar_poses.size() > kVirtualPosesKept) virtual_lidar_poses.erase(virtual_lidar_poses.begin());
        OnVirtualScan(stamp);
      }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      topics::kVirtualLidar, dds::QosOf(topics::kVirtualLidar),
      [this](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) {
        msgs::LidarScan scan;
        try {
          scan = msgs::FromPointCloud2(cloud);
        } catch (const std::exception& e) {
          node.GetCounter("virtual_scan malformed").fetch_add(1);
          return;
        }
        const std::int64_t stamp = msgs::ToNanoseconds(cloud.header().stamp());
        std::lock_guard<std::mutex> lock(mutex);
        virtual_clouds[stamp] = std::move(scan.points);
        while (virtual_clouds.size() > 5) virtual_clouds.erase(virtual_clouds.begin());
        OnVirtualScan(stamp);
      }));
}

void ColocationNode::Impl::OnVirtualScan(std::int64_t stamp_ns) {
  const auto pose = virtual_lidar_poses.find(stamp_ns);
  const auto cloud = virtual_clouds.find(stamp_ns);
  if (pose == virtual_lidar_poses.end() || cloud == virtual_clouds.end()) return;
  // The virtual world publishes the base pose the scan was rendered at; the cloud is in the
  // lidar frame, mounted as the real one.
  colocation.AddVirtualScan(stamp_ns, pose->second * colocation.config().X_base_imu * colocation.config().X_imu_lidar,
                            cloud->second);
  if (const std::vector<LidarPoint>* real = colocation.RecentScan(stamp_ns)) {
    last_vr = MeasureVrMatching(*real, cloud->second);
    if (last_vr->associated > 0) {
      ++stats.virtual_scans_matched;
      vr_sum_m += last_vr->mean_m;
      stats.mean_vr_matching_error_m = vr_sum_m / static_cast<double>(stats.virtual_scans_matched);
    }
  }
  virtual_clouds.erase(cloud);
}

void ColocationNode::Impl::OnImu(const sensor_msgs::msg::Imu& imu) {
  ImuReading reading;
  reading.t_ns = msgs::ToNanoseconds(imu.header().stamp());
  reading.accel = msgs::ToEigen(imu.linear_acceleration());
  reading.gyro = msgs::ToEigen(imu.angular_velocity());
  std::optional<PoseOutput> pose;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.imu;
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
  if (scan.skipped_non_finite > 0) node.GetCounter("points non_finite").fetch_add(scan.skipped_non_finite);
  if (!scan.has_time) node.GetCounter("scan without point times").fetch_add(1);
  std::lock_guard<std::mutex> lock(mutex);
  colocation.AddScan(msgs::ToNanoseconds(cloud.header().stamp()), scan.points);
  PublishReports();
}

void ColocationNode::Impl::PublishPose(const PoseOutput& pose) {
  const Eigen::Matrix3d R_odom_base = pose.X_odom_base.linear();
  real_odom->Publish(msgs::ToOdometryMsg(MakeHeader(pose.t_ns, frames::kOdom), frames::kBase, pose.X_odom_base,
                                         R_odom_base.transpose() * pose.v_odom, pose.omega_base));
  const Eigen::Matrix3d R_virtual_base = pose.X_virtual_base.linear();
  virtual_odom->Publish(msgs::ToOdometryMsg(MakeHeader(pose.t_ns, frames::kVirtualWorld), frames::kBase,
                                            pose.X_virtual_base, R_virtual_base.transpose() * pose.v_virtual,
                                            pose.omega_base));
}

void ColocationNode::Impl::PublishReports() {
  for (const ScanReport& report : colocation.TakeScanReports()) {
    if (report.skipped.empty()) {
      ++stats.scans_processed;
    } else {
      ++stats.scans_skipped;
    }
    if (report.skipped == "initialising") continue;  // one line per scan while waiting says nothing new
    const ColocationCounters& counters = colocation.counters();
    const LisFilter& filter = colocation.filter();
    svr_msgs::msg::ColocationStatus message;
    message.header(MakeHeader(report.stamp_ns, frames::kVirtualWorld));
    message.state(StateCode(report.status));
    message.method(config.method);
    message.updated(report.update.updated);
    message.skipped(report.skipped);
    message.effective_points(static_cast<std::uint32_t>(report.update.real_effective_points));
    message.virtual_effective_points(static_cast<std::uint32_t>(report.update.virtual_effective_points));
    message.iterations(static_cast<std::uint32_t>(report.update.iterations));
    message.converged(report.update.converged);
    message.degenerate(report.update.degenerate);
    message.latency_ms(static_cast<float>(report.wall_ms));
    if (last_vr) {
      message.vr_matching_error_m(static_cast<float>(last_vr->mean_m));
      message.vr_matching_p95_m(static_cast<float>(last_vr->p95_m));
      message.vr_matched_points(static_cast<std::uint32_t>(last_vr->associated));
    }
    message.virtual_from_real(msgs::ToTransformMsg(filter.X_virtual_odom()));
    const Matrix6d& S = filter.transform_covariance();
    message.transform_sigma_xy_m(static_cast<float>(std::sqrt(std::max(S(0, 0), S(1, 1)))));
    message.transform_sigma_yaw_rad(static_cast<float>(std::sqrt(S(5, 5))));
    message.dropped_imu(counters.imu_out_of_order + counters.imu_non_finite);
    message.dropped_scans(counters.scans_out_of_order + counters.scans_without_imu + counters.scans_no_effective_points);
    message.dropped_points(counters.points_non_finite + counters.points_blind + counters.points_far);
    message.reinitialisations(counters.reinitialisations);
    status->Publish(message);
    stats.status = ToString(report.status);
    if (report.pose) {
      const std::int64_t t = report.end_ns;
      virtual_from_real->Publish(TransformOf(t, frames::kVirtualWorld, frames::kOdom, filter.X_virtual_odom()));
      tf2_msgs::msg::TFMessage transforms;
      transforms.transforms().push_back(TransformOf(t, frames::kVirtualWorld, frames::kOdom, filter.X_virtual_odom()));
      transforms.transforms().push_back(TransformOf(t, frames::kOdom, frames::kBase, report.pose->X_odom_base));
      tf->Publish(transforms);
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
  auto next_log = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::chrono::steady_clock::now() < next_log) continue;
    next_log += std::chrono::seconds(5);
    const ColocationRunStats s = Stats();
    spdlog::info("colocation: {} | imu {} | scans processed {} skipped {} | VR matching {:.1f} cm over {} scans",
                 s.status.empty() ? "waiting for data" : s.status, s.imu, s.scans_processed, s.scans_skipped,
                 100 * s.mean_vr_matching_error_m, s.virtual_scans_matched);
  }
}

ColocationRunStats ColocationNode::Stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ColocationRunStats s = impl_->stats;
  s.status = ToString(impl_->colocation.status());
  return s;
}

}  // namespace svr::colocation
