#pragma once

// A standing-in twin for tests of the policy node: the ego pose on /svr/coloc/virtual_odom at
// 50 Hz, stamped with the system clock, from construction until Stop() or destruction.

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "nav_msgs/msg/Odometry.h"
#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"

namespace svr::testing {

class EgoPoseStream {
 public:
  /// Publishes on @p node an ego at the world origin, heading +x, at @p speed_mps.
  EgoPoseStream(dds::Node& node, double speed_mps)
      : odom_(node.CreatePublisher<nav_msgs::msg::Odometry>(dds::topics::kVirtualOdom,
                                                            dds::QosOf(dds::topics::kVirtualOdom))) {
    thread_ = std::thread([this, speed_mps] {
      while (!stop_) {
        nav_msgs::msg::Odometry message;
        message.header(msgs::MakeHeader(SystemNowNs(), dds::frames::kVirtualWorld));
        message.pose().pose().orientation().w(1.0);
        message.twist().twist().linear().x(speed_mps);
        odom_->Publish(message);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~EgoPoseStream() { Stop(); }
  EgoPoseStream(const EgoPoseStream&) = delete;
  EgoPoseStream& operator=(const EgoPoseStream&) = delete;

  /// No pose from now on (the node's pose goes stale).
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> odom_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace svr::testing
