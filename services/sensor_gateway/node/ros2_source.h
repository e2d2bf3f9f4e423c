#pragma once

// The gateway's `ros2` source: a real robot's driver topics relayed to SVR's names, bytes as
// they came (our IDL types are ROS 2's); optionally a LaserScan turned into the lidar cloud;
// the arbitrated command written to the driver as /cmd_vel (Twist or AckermannDriveStamped).

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "ackermann_msgs/msg/AckermannDriveStamped.h"
#include "command_intake.h"
#include "geometry_msgs/msg/Twist.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/dds/node.h"
#include "svr/dds/raw_type.h"
#include "svr/gateway/gateway_config.h"
#include "svr/vehicle/bicycle.h"

namespace svr::gateway {

class Ros2Source {
 public:
  /// Creates the relays, the scan conversion and the command writer on @p node.
  /// @throws std::invalid_argument for a relay whose type is not a ROS 2 type name; what
  ///   dds::Node throws for an endpoint it cannot create.
  Ros2Source(dds::Node& node, const Ros2SourceConfig& config, const vehicle::VehicleParams& params);
  Ros2Source(const Ros2Source&) = delete;
  Ros2Source& operator=(const Ros2Source&) = delete;

  /// Writes @p intake's command to the robot and publishes the status at @p status_rate_hz
  /// (node clock) until @p stop becomes true; the relays run on DDS threads meanwhile.
  void Run(const std::atomic<bool>& stop, double status_rate_hz, CommandIntake& intake);

  /// Samples relayed robot -> SVR so far.
  std::uint64_t relayed() const { return relayed_.load(); }

 private:
  dds::Node& node_;
  vehicle::VehicleParams params_;
  std::atomic<std::uint64_t> relayed_{0};
  std::atomic<double> latest_speed_m_s_{0.0};  // the robot's odometry, for /cmd_vel
  std::vector<std::unique_ptr<dds::Publisher<dds::RawMessage>>> relay_publishers_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::PointCloud2>> scan_cloud_;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::Twist>> cmd_twist_;
  std::unique_ptr<dds::Publisher<ackermann_msgs::msg::AckermannDriveStamped>> cmd_ackermann_;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions_;  // last: their callbacks use the rest
};

}  // namespace svr::gateway
