#pragma once

// The gateway's drive-command intake: DriveCommand, DriveMode and EmergencyStop in, through
// one CommandArbiter (svr/gateway/command_arbiter.h), DriveStatus out. The DDS callbacks and
// the source's control loop share the arbiter under one mutex.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/gateway/command_arbiter.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveStatus.h"

namespace svr::gateway {

class CommandIntake {
 public:
  /// Creates the /svr/drive/status writer and the command, mode and emergency-stop
  /// subscriptions on @p node. Commands are judged at @p control_now (called on DDS threads):
  /// the source's clock, which the senders stamp with.
  /// @throws svr::ConfigError if config.Validate() does; what dds::Node throws.
  CommandIntake(dds::Node& node, const CommandArbiterConfig& config, std::function<Nanoseconds()> control_now);
  CommandIntake(const CommandIntake&) = delete;
  CommandIntake& operator=(const CommandIntake&) = delete;

  /// The command to apply at @p now_ns (CommandArbiter::Output).
  ArbiterOutput Arbitrate(Nanoseconds now_ns);
  /// Publishes /svr/drive/status for @p output, stamped @p now_ns.
  void PublishStatus(Nanoseconds now_ns, const ArbiterOutput& output);

  /// Whether any drive command was accepted yet.
  bool any_command_accepted() const { return any_command_accepted_.load(); }
  std::uint64_t commands_received() const { return commands_received_.load(); }
  ArbiterCounters counters() const;

 private:
  void OnDriveCommand(const svr_msgs::msg::DriveCommand& message);

  dds::Node& node_;
  std::function<Nanoseconds()> control_now_;
  mutable std::mutex arbiter_mutex_;
  CommandArbiter arbiter_;
  std::atomic<bool> any_command_accepted_{false};
  std::atomic<std::uint64_t> commands_received_{0};
  dds::Counter& rejected_counter_;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::DriveStatus>> status_;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions_;  // last: their callbacks use the rest
};

}  // namespace svr::gateway
