#pragma once

// Watching a closed loop from a test: what the robot did, independent of any service's view.

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "nav_msgs/msg/Odometry.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveStatus.h"

namespace svr::testing {

/// The robot as a test watches it: the sim's ground truth, the drive commands and the
/// gateway's status, from a participant of its own (in the robot's namespace for a two-host
/// test, so it keeps seeing them when the link is cut).
class RobotObserver {
 public:
  struct Truth {
    std::int64_t t_ns = 0;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    double speed = 0;
  };
  struct Status {
    std::int64_t t_ns = 0;
    int state = 0;
  };

  explicit RobotObserver(const std::string& name = "robot_observer") {
    dds::NodeOptions options;
    options.name = name;
    options.heartbeat_period = std::chrono::milliseconds(0);
    node_ = std::make_unique<dds::Node>(options);
    subscriptions_.push_back(node_->CreateSubscription<nav_msgs::msg::Odometry>(
        dds::topics::kSimGroundTruthOdom, dds::TopicQos::Sensor(200),
        [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          truth_.push_back({msgs::ToNanoseconds(odom.header().stamp()),
                            {odom.pose().pose().position().x(), odom.pose().pose().position().y()},
                            odom.twist().twist().linear().x()});
        }));
    subscriptions_.push_back(node_->CreateSubscription<svr_msgs::msg::DriveCommand>(
        dds::topics::kDriveCommand, dds::QosOf(dds::topics::kDriveCommand),
        [this](const svr_msgs::msg::DriveCommand& command, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          last_command_ns_ = msgs::ToNanoseconds(command.header().stamp());
        }));
    subscriptions_.push_back(node_->CreateSubscription<svr_msgs::msg::DriveStatus>(
        dds::topics::kDriveStatus, dds::QosOf(dds::topics::kDriveStatus),
        [this](const svr_msgs::msg::DriveStatus& status, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          status_.push_back({msgs::ToNanoseconds(status.header().stamp()), status.state()});
        }));
  }
  std::vector<Truth> truth() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_;
  }
  std::vector<Status> status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }
  std::optional<std::int64_t> last_command_ns() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_command_ns_;
  }
  double SimTimeS() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_.empty() ? 0 : static_cast<double>(truth_.back().t_ns) * 1e-9;
  }
  /// Whether the gateway ever reported a watchdog stop.
  bool watchdog_seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Status& s : status_) {
      if (s.state == svr_msgs::msg::DriveStatus_Constants::STATE_WATCHDOG_STOP) return true;
    }
    return false;
  }
  double Speed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return truth_.empty() ? 0 : truth_.back().speed;
  }

 private:
  std::unique_ptr<dds::Node> node_;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions_;
  mutable std::mutex mutex_;
  std::vector<Truth> truth_;
  std::vector<Status> status_;
  std::optional<std::int64_t> last_command_ns_;
};

}  // namespace svr::testing
