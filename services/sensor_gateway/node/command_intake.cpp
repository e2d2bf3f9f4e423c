#include "command_intake.h"

#include <spdlog/spdlog.h>

#include <optional>
#include <string>
#include <utility>

#include "conversions.h"
#include "svr/dds/topics.h"
#include "svr/base/log_throttle.h"
#include "svr/msgs/header.h"
#include "svr_msgs/msg/DriveMode.h"
#include "svr_msgs/msg/EmergencyStop.h"

namespace svr::gateway {

namespace topics = dds::topics;

CommandIntake::CommandIntake(dds::Node& node, const CommandArbiterConfig& config,
                             std::function<Nanoseconds()> control_now)
    : node_(node),
      control_now_(std::move(control_now)),
      arbiter_(config),
      rejected_counter_(node.GetCounter("drive_cmd rejected")) {
  status_ = node_.CreatePublisher<svr_msgs::msg::DriveStatus>(topics::kDriveStatus, dds::QosOf(topics::kDriveStatus));
  subscriptions_.push_back(node_.CreateSubscription<svr_msgs::msg::DriveCommand>(
      topics::kDriveCommand, dds::QosOf(topics::kDriveCommand),
      [this](const svr_msgs::msg::DriveCommand& message, const dds::MessageInfo&) { OnDriveCommand(message); }));
  subscriptions_.push_back(node_.CreateSubscription<svr_msgs::msg::DriveMode>(
      topics::kDriveMode, dds::QosOf(topics::kDriveMode),
      [this](const svr_msgs::msg::DriveMode& message, const dds::MessageInfo&) {
        const std::optional<DriveMode> mode = ToDriveMode(message);
        if (!mode) {
          node_.GetCounter("drive_mode invalid").fetch_add(1);
          spdlog::warn("drive mode {} from '{}' is not a mode; ignored", message.mode(), message.requested_by());
          return;
        }
        std::lock_guard<std::mutex> lock(arbiter_mutex_);
        if (*mode != arbiter_.mode()) spdlog::info("drive mode {} (requested by '{}')", ToString(*mode), message.requested_by());
        arbiter_.SetMode(*mode);
      }));
  subscriptions_.push_back(node_.CreateSubscription<svr_msgs::msg::EmergencyStop>(
      topics::kEmergencyStop, dds::QosOf(topics::kEmergencyStop),
      [this](const svr_msgs::msg::EmergencyStop& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(arbiter_mutex_);
        if (message.engaged()) {
          spdlog::warn("EMERGENCY STOP engaged by '{}': {}", message.source(), message.reason());
        } else if (arbiter_.emergency_stop_engaged()) {
          spdlog::warn("emergency stop cleared by '{}': {}", message.source(), message.reason());
        }
        arbiter_.SetEmergencyStop(message.engaged(), message.reason() + " (from " + message.source() + ")");
      }));
}

void CommandIntake::OnDriveCommand(const svr_msgs::msg::DriveCommand& message) {
  commands_received_.fetch_add(1);
  const DriveRequest request = ToDriveRequest(message);
  const Nanoseconds now = control_now_();
  SubmitResult result;
  {
    std::lock_guard<std::mutex> lock(arbiter_mutex_);
    result = arbiter_.Submit(request, now);
  }
  if (result == SubmitResult::kAccepted) {
    any_command_accepted_ = true;
    return;
  }
  const std::uint64_t count = rejected_counter_.fetch_add(1) + 1;
  node_.GetCounter(std::string("drive_cmd rejected_") + ToString(result)).fetch_add(1);
  if (base::WorthALogLine(count)) {
    spdlog::warn(
        "drive command from {} rejected ({}): stamp {:.3f} s at {:.3f} s, steer {:.3f} throttle {:.3f} brake "
        "{:.3f} [{} rejected so far]",
        ToString(request.source), ToString(result), NsToSeconds(request.stamp_ns), NsToSeconds(now), request.steer,
        request.throttle, request.brake, count);
  }
}

ArbiterOutput CommandIntake::Arbitrate(Nanoseconds now_ns) {
  std::lock_guard<std::mutex> lock(arbiter_mutex_);
  return arbiter_.Output(now_ns);
}

void CommandIntake::PublishStatus(Nanoseconds now_ns, const ArbiterOutput& output) {
  DriveMode mode;
  std::uint64_t rejected;
  {
    std::lock_guard<std::mutex> lock(arbiter_mutex_);
    mode = arbiter_.mode();
    rejected = arbiter_.counters().rejected();
  }
  status_->Publish(ToDriveStatusMsg(output, mode, rejected, msgs::MakeHeader(now_ns, dds::frames::kBase)));
}

ArbiterCounters CommandIntake::counters() const {
  std::lock_guard<std::mutex> lock(arbiter_mutex_);
  return arbiter_.counters();
}

}  // namespace svr::gateway
