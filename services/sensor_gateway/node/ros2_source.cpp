#include "ros2_source.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "conversions.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "svr/base/time.h"
#include "svr/dds/timer.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"
#include "svr/msgs/laser_scan.h"
#include "svr/msgs/pointcloud2.h"

namespace svr::gateway {
namespace {

// How often Run checks for the stop; the work runs on DDS and timer threads.
constexpr std::chrono::milliseconds kStopPollPeriod{50};

}  // namespace

Ros2Source::Ros2Source(dds::Node& node, const Ros2SourceConfig& config, const vehicle::VehicleParams& params)
    : node_(node), params_(params) {
  // The speed for /cmd_vel comes from the robot's odometry. Typed before raw: one participant
  // holds one type support per type (see svr::dds::Node).
  subscriptions_.push_back(node_.CreateSubscription<nav_msgs::msg::Odometry>(
      config.topics.odom, dds::TopicQos::Sensor(),
      [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        const double speed = odom.twist().twist().linear().x();
        if (std::isfinite(speed)) latest_speed_m_s_ = speed;
      }));
  for (const TopicRoute& route : config.RelayedRoutes()) {
    const std::optional<std::string> dds_type = dds::DdsTypeNameFromRos(route.type);
    if (!dds_type) throw std::invalid_argument("ros2 source: bad type name " + route.type);
    relay_publishers_.push_back(node_.CreateRawPublisher(route.to, *dds_type, dds::QosOf(route.to)));
    dds::Publisher<dds::RawMessage>* publisher = relay_publishers_.back().get();
    subscriptions_.push_back(node_.CreateRawSubscription(
        route.from, *dds_type, dds::TopicQos::Sensor(),
        [this, publisher](const dds::RawMessage& message, const dds::MessageInfo&) {
          if (publisher->Publish(message)) relayed_.fetch_add(1);
        }));
    spdlog::info("ros2 source: {} -> {} ({})", route.from, route.to, route.type);
  }
  if (!config.scan.empty()) {
    scan_cloud_ = node_.CreatePublisher<sensor_msgs::msg::PointCloud2>(config.topics.svr_lidar_points,
                                                                      dds::QosOf(dds::topics::kRealLidar));
    subscriptions_.push_back(node_.CreateSubscription<sensor_msgs::msg::LaserScan>(
        config.scan, dds::TopicQos::Sensor(), [this](const sensor_msgs::msg::LaserScan& scan, const dds::MessageInfo&) {
          const msgs::PlanarScanPoints points = msgs::FromLaserScan(scan);  // throws: counted drop
          if (scan_cloud_->Publish(msgs::ToPointCloud2(points.scan.points, scan.header()))) relayed_.fetch_add(1);
        }));
    spdlog::info("ros2 source: {} (LaserScan) -> {} (PointCloud2)", config.scan, config.topics.svr_lidar_points);
  }
  if (config.command_output == CommandOutput::kTwist) {
    cmd_twist_ = node_.CreatePublisher<geometry_msgs::msg::Twist>(config.topics.cmd_vel, dds::TopicQos::State());
  } else {
    cmd_ackermann_ = node_.CreatePublisher<ackermann_msgs::msg::AckermannDriveStamped>(config.topics.cmd_vel,
                                                                                      dds::TopicQos::State());
  }
}

void Ros2Source::Run(const std::atomic<bool>& stop, double status_rate_hz, CommandIntake& intake) {
  const double period_s = 1.0 / status_rate_hz;
  node_.SetHealth(dds::Health::kOk, "");
  const std::chrono::nanoseconds period(static_cast<std::int64_t>(period_s * static_cast<double>(kNanosecondsPerSecond)));
  dds::PeriodicTimer timer(node_, "cmd_vel", period,
                           [this, period_s, &intake](std::int64_t now_ns) {
                             const ArbiterOutput output = intake.Arbitrate(now_ns);
                             const TwistCommand twist =
                                 TwistFromCommand(output.applied, latest_speed_m_s_.load(), params_, period_s);
                             if (cmd_twist_) {
                               cmd_twist_->Publish(ToTwistMsg(twist));
                             } else {
                               cmd_ackermann_->Publish(ToAckermannMsg(AckermannFromCommand(output.applied, twist, params_),
                                                                      msgs::MakeHeader(now_ns, dds::frames::kBase)));
                             }
                             intake.PublishStatus(now_ns, output);
                           });
  while (!stop) std::this_thread::sleep_for(kStopPollPeriod);
}

}  // namespace svr::gateway
