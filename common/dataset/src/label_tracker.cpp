#include "svr/dataset/label_tracker.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"
#include "svr_msgs/msg/CollisionEventPubSubTypes.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "svr_msgs/msg/RouteCommandPubSubTypes.h"
#include "svr_msgs/msg/ScenarioStatePubSubTypes.h"

namespace svr::dataset {
namespace {

namespace ss = svr_msgs::msg::ScenarioState_Constants;

/// The latest decoded message of one side topic and when the recorder received it.
template <class Msg>
struct Latest {
  std::optional<Msg> message;
  std::int64_t receive_time_ns = 0;
};

const char* PhaseName(std::uint8_t phase) {
  switch (phase) {
    case ss::PHASE_WAITING_FOR_EGO: return "WAITING_FOR_EGO";
    case ss::PHASE_RUNNING: return "RUNNING";
    case ss::PHASE_FINISHED: return "FINISHED";
    default: return "UNKNOWN";
  }
}

const char* OutcomeName(std::uint8_t outcome) {
  switch (outcome) {
    case ss::OUTCOME_PENDING: return "PENDING";
    case ss::OUTCOME_PASSED: return "PASSED";
    case ss::OUTCOME_FAILED: return "FAILED";
    default: return "UNKNOWN";
  }
}

double YawOf(const geometry_msgs::msg::Quaternion& q_msg) {
  const Eigen::Quaterniond q = msgs::ToEigen(q_msg);  // throws ConversionError for a non-unit q
  // Rotation about z of R_virtual_base (ZYX Euler), in (-pi, pi].
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

// The latest message of each side topic received at or before the current image, on the
// recorder's clock (the state the policy could have had when the frame arrived).
struct LabelTracker::Impl {
  explicit Impl(ExportTopics topics_in) : t(std::move(topics_in)) {}
  ExportTopics t;

  Latest<svr_msgs::msg::DriveCommand> drive;
  Latest<nav_msgs::msg::Odometry> wheel;
  Latest<nav_msgs::msg::Odometry> pose;
  double pose_yaw = 0;
  Latest<svr_msgs::msg::RouteCommand> route;
  Latest<svr_msgs::msg::ScenarioState> scenario;
  std::uint64_t ego_collisions = 0;  // CollisionEvents involving the ego since the scenario began

  // Takes one side topic's message. Returns how many of its decodings failed (0 or 1); a
  // message that fails keeps the previous state, which then ages out by max_age_s.
  int Observe(const std::string& topic, const std::vector<std::uint8_t>& cdr, std::int64_t now_ns) {
    if (topic == t.drive_command) {
      svr_msgs::msg::DriveCommand command;
      if (!dds::DecodeCdr<svr_msgs::msg::DriveCommandPubSubType>(cdr, command)) return 1;
      drive = {std::move(command), now_ns};
    } else if (topic == t.wheel_odom || topic == t.virtual_odom) {
      // Both may name one topic (e.g. the ground truth as pose and speed); each keeps its own state.
      nav_msgs::msg::Odometry odom;
      if (!dds::DecodeCdr<nav_msgs::msg::OdometryPubSubType>(cdr, odom)) return 1;
      int failures = 0;
      if (topic == t.virtual_odom) {
        try {
          pose_yaw = YawOf(odom.pose().pose().orientation());
          pose = {odom, now_ns};
        } catch (const msgs::ConversionError&) {
          failures = 1;  // a non-unit quaternion: the pose is not usable
        }
      }
      if (topic == t.wheel_odom) wheel = {odom, now_ns};
      return failures;
    } else if (topic == t.route_command) {
      svr_msgs::msg::RouteCommand command;
      if (!dds::DecodeCdr<svr_msgs::msg::RouteCommandPubSubType>(cdr, command)) return 1;
      route = {std::move(command), now_ns};
    } else if (topic == t.scenario_state) {
      svr_msgs::msg::ScenarioState state;
      if (!dds::DecodeCdr<svr_msgs::msg::ScenarioStatePubSubType>(cdr, state)) return 1;
      // A new scenario (another name, or its clock starting over) clears "collided".
      if (scenario.message &&
          (scenario.message->scenario() != state.scenario() || state.scenario_time() < scenario.message->scenario_time())) {
        ego_collisions = 0;
      }
      scenario = {std::move(state), now_ns};
    } else if (topic == t.collisions) {
      svr_msgs::msg::CollisionEvent event;
      if (!dds::DecodeCdr<svr_msgs::msg::CollisionEventPubSubType>(cdr, event)) return 1;
      if (event.first() == "ego" || event.other() == "ego") ++ego_collisions;
    }
    return 0;
  }

  // Why a frame at @p now_ns cannot be a row, in the order of importance: the action label
  // first, then the inputs; nullopt if every input is there and fresh.
  std::optional<SkipReason> MissingOrStale(std::int64_t now_ns, std::int64_t max_age_ns) const {
    const auto check = [&](std::int64_t received_ns, bool have, SkipReason absent, SkipReason stale) -> std::optional<SkipReason> {
      if (!have) return absent;
      if (now_ns - received_ns > max_age_ns) return stale;
      return std::nullopt;
    };
    if (auto reason = check(drive.receive_time_ns, drive.message.has_value(), SkipReason::kNoDriveCommand,
                            SkipReason::kStaleDriveCommand)) {
      return reason;
    }
    if (auto reason = check(wheel.receive_time_ns, wheel.message.has_value(), SkipReason::kNoSpeed, SkipReason::kStaleSpeed)) {
      return reason;
    }
    return check(pose.receive_time_ns, pose.message.has_value(), SkipReason::kNoPose, SkipReason::kStalePose);
  }

  // The row of a frame received at @p now_ns and captured at @p stamp_ns.
  DatasetRow Row(std::int64_t now_ns, std::int64_t stamp_ns) const {
    const auto& d = *drive.message;
    const auto age_s = [&](std::int64_t received_ns) { return static_cast<double>(now_ns - received_ns) * 1e-9; };
    DatasetRow row;
    row.time_ns = now_ns;
    row.image_stamp_ns = stamp_ns;
    row.steer = d.steer();
    row.throttle = d.throttle();
    row.brake = d.brake();
    row.command = d.command();
    row.drive_source = d.source();
    row.drive_age_s = age_s(drive.receive_time_ns);
    row.speed_mps = wheel.message->twist().twist().linear().x();
    row.speed_age_s = age_s(wheel.receive_time_ns);
    const auto& p = pose.message->pose().pose().position();
    row.pose_x_m = p.x();
    row.pose_y_m = p.y();
    row.pose_yaw_rad = pose_yaw;
    row.pose_age_s = age_s(pose.receive_time_ns);
    if (route.message) {
      row.route_command = route.message->command();
      row.distance_to_junction_m = route.message->distance_to_junction();
    }
    if (scenario.message) {
      row.scenario = ScenarioTags{scenario.message->scenario(), PhaseName(scenario.message->phase()),
                                  OutcomeName(scenario.message->outcome())};
    }
    row.collided = ego_collisions > 0 || (scenario.message && scenario.message->collisions() > 0);
    return row;
  }
};

const char* SkipReasonName(SkipReason reason) {
  switch (reason) {
    case SkipReason::kNoDriveCommand: return "no_drive_command";
    case SkipReason::kStaleDriveCommand: return "stale_drive_command";
    case SkipReason::kNoSpeed: return "no_speed";
    case SkipReason::kStaleSpeed: return "stale_speed";
    case SkipReason::kNoPose: return "no_pose";
    case SkipReason::kStalePose: return "stale_pose";
    case SkipReason::kImageUndecodable: return "image_undecodable";
    case SkipReason::kUnsupportedEncoding: return "unsupported_encoding";
  }
  return "unknown";
}

LabelTracker::LabelTracker(ExportTopics topics) : impl_(std::make_unique<Impl>(std::move(topics))) {}
LabelTracker::~LabelTracker() = default;

bool LabelTracker::Observe(const std::string& topic, const std::vector<std::uint8_t>& cdr, std::int64_t now_ns) {
  return impl_->Observe(topic, cdr, now_ns) == 0;
}

std::optional<SkipReason> LabelTracker::MissingOrStale(std::int64_t now_ns, std::int64_t max_age_ns) const {
  return impl_->MissingOrStale(now_ns, max_age_ns);
}

DatasetRow LabelTracker::Row(std::int64_t now_ns, std::int64_t stamp_ns) const {
  if (!impl_->drive.message || !impl_->wheel.message || !impl_->pose.message) {
    throw std::logic_error("LabelTracker::Row: no drive command, speed or pose yet");
  }
  return impl_->Row(now_ns, stamp_ns);
}

}  // namespace svr::dataset
