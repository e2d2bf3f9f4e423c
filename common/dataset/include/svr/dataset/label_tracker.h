#pragma once

// The labels of a camera frame from a recorded bag: the latest message of each side topic
// (drive command, wheel speed, twin pose, route command, scenario state, collisions) received
// at or before the frame, on the recorder's one clock, and whether they are fresh enough to
// label it. Used by `svr bag export` and by the offline synthesis of datasets from a bag, so
// that both pair a frame with exactly the same labels. Decodes CDR with the generated types;
// no DDS entities.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "svr/dataset/dataset_writer.h"

namespace svr::dataset {

/// The side topics a frame is paired with; defaults as docs/topics.md names them.
struct ExportTopics {
  std::string drive_command = "/svr/drive/cmd";             ///< svr_msgs/msg/DriveCommand (required per frame)
  std::string wheel_odom = "/svr/real/wheel_odom";          ///< nav_msgs/msg/Odometry, twist.linear.x = speed (required)
  std::string virtual_odom = "/svr/coloc/virtual_odom";     ///< nav_msgs/msg/Odometry, pose in the virtual world (required)
  std::string route_command = "/svr/route/command";         ///< svr_msgs/msg/RouteCommand (optional)
  std::string scenario_state = "/svr/virtual/scenario_state";  ///< svr_msgs/msg/ScenarioState (optional)
  std::string collisions = "/svr/virtual/collisions";       ///< svr_msgs/msg/CollisionEvent (optional)
};

/// Why an image message in the time range did not become a row.
enum class SkipReason {
  kNoDriveCommand,      ///< no drive command received yet
  kStaleDriveCommand,   ///< the latest is older than max_age_s
  kNoSpeed,             ///< no wheel odometry received yet
  kStaleSpeed,
  kNoPose,              ///< no virtual-world pose received yet
  kStalePose,
  kImageUndecodable,    ///< the Image's CDR bytes do not decode, or its size/step/data disagree
  kUnsupportedEncoding, ///< not rgb8, bgr8, rgba8, bgra8 or mono8
};
inline constexpr std::size_t kSkipReasonCount = 8;

/// "no_drive_command", "stale_drive_command", ...: the key in dataset.yaml and the CLI summary.
const char* SkipReasonName(SkipReason reason);

/// The side state of a bag read in receive order.
class LabelTracker {
 public:
  explicit LabelTracker(ExportTopics topics);
  ~LabelTracker();
  LabelTracker(const LabelTracker&) = delete;
  LabelTracker& operator=(const LabelTracker&) = delete;

  /// Takes a message of @p topic received at @p now_ns (a topic that is not a side topic is
  /// ignored). @returns false when the message does not decode into the topic's type (or a
  /// pose has a non-unit quaternion): the previous state stays and ages out by max_age.
  bool Observe(const std::string& topic, const std::vector<std::uint8_t>& cdr, std::int64_t now_ns);

  /// Why a frame received at @p now_ns cannot be labelled, in the order of importance (the
  /// action first, then the inputs); nullopt when drive command, speed and pose are there and
  /// none is older than @p max_age_ns.
  std::optional<SkipReason> MissingOrStale(std::int64_t now_ns, std::int64_t max_age_ns) const;

  /// The row of a frame received at @p now_ns and captured at @p stamp_ns.
  /// @throws std::logic_error unless MissingOrStale(now_ns, any) would pass the presence checks.
  DatasetRow Row(std::int64_t now_ns, std::int64_t stamp_ns) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::dataset
