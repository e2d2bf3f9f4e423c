#pragma once

// What the policy node keeps between messages and decides at each control tick, without DDS:
// whether the ego pose is fresh enough to drive on, where the ego is along the route and which
// high-level command holds there, the driver's input or the standstill to hold, one command
// per instant, and the route planner's report.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "svr/policy/policy.h"
#include "svr/scenario/route.h"
#include "svr/world/world.h"

namespace svr::policy {

/// A pose older than this (node time) is not driven on: the gateway's watchdog stops the robot.
inline constexpr std::int64_t kMaxPoseAgeNs = 500'000'000;

/// The ego is looked for this far behind and ahead of its last route position, m
/// (Route::ProjectNear): a window, so that a route passing near itself does not make the
/// progress jump; wider ahead, where the ego drives.
inline constexpr double kProjectionBehindM = 0.5;
inline constexpr double kProjectionAheadM = 1.5;

/// DriveDecision::reason of HoldDecision().
inline constexpr char kHoldReason[] = "no ego pose yet: standing";

/// The standstill sent without a fresh pose under hold_without_pose: full brake, nothing else.
DriveDecision HoldDecision();

/// The ego as the odometry gives it.
struct EgoState {
  std::int64_t stamp_ns = 0;  ///< node time
  world::Pose2 pose;          ///< X_W_base
  double speed_mps = 0;
};

/// What the route planner publishes.
struct RouteReport {
  HighLevelCommand command = HighLevelCommand::kFollowLane;
  /// Intersection id of the next junction, "" when following the lane or none is ahead.
  std::string junction;
  double distance_to_junction_m = 0;  ///< to where the path enters it; infinity if none
  double progress_m = 0;              ///< s - start_s, m
  double length_m = 0;                ///< the route's, m
};

/// Where the ego is along the route and which high-level command holds there.
class RouteProgress {
 public:
  /// @p announce_distance_m: a junction's command is given this far before it (Route::CommandAt).
  RouteProgress(scenario::Route route, double announce_distance_m);

  /// Projects @p p_W_ego onto the route within [s - kProjectionBehindM, s + kProjectionAheadM]
  /// of the last s (around the route's start the first time) and takes the command there.
  void Update(const Eigen::Vector2d& p_W_ego);

  /// The ego was carried to route arc length @p s_m: the next Update searches around it.
  void Relocate(double s_m);

  /// Whether Update has run.
  bool valid() const { return valid_; }
  /// Route s of the ego at the last Update, m (0 before one).
  double s() const { return s_; }
  /// The command at s(); kFollowLane before the first Update.
  HighLevelCommand command() const { return command_; }
  const scenario::Route& route() const { return route_; }
  /// The planner's report at s(); nullopt before the first Update.
  std::optional<RouteReport> Report() const;

 private:
  scenario::Route route_;
  double announce_distance_m_;
  double s_ = 0;
  bool valid_ = false;
  HighLevelCommand command_ = HighLevelCommand::kFollowLane;
};

/// What a control tick does.
enum class TickAction {
  kSkip,   ///< send nothing: the gateway holds or brakes the robot
  kHold,   ///< send HoldDecision()
  kDrive,  ///< send the driver's decision on ControlTick::input
};

struct ControlTick {
  TickAction action = TickAction::kSkip;
  PolicyInput input;  ///< set for kDrive
};

struct ControlStateConfig {
  double announce_distance_m = 1.5;  ///< PolicyNodeConfig::announce_distance_m
  bool hold_without_pose = false;    ///< PolicyNodeConfig::hold_without_pose
  bool privileged = false;           ///< the driver reads obstacles and lights (Policy::privileged)
};

/// The newest inputs of a driver and the rule of each control tick.
class ControlState {
 public:
  ControlState(scenario::Route route, const ControlStateConfig& config);

  void SetEgo(const EgoState& ego) { ego_ = ego; }
  /// Replaces the obstacle list; the first one lets a privileged driver start.
  void SetObstacles(std::vector<Obstacle> obstacles);
  void SetLight(const std::string& id, world::LightState state) { lights_[id] = state; }
  /// Replaces the newest camera image (a learned driver's input; its age is the driver's to judge).
  void SetCamera(CameraImage image) { camera_ = std::move(image); }
  /// The newest camera image; none before the first SetCamera.
  const std::optional<CameraImage>& camera() const { return camera_; }

  /// The tick at @p now_ns. Without an ego pose at most kMaxPoseAgeNs old, or for a
  /// privileged driver before the first obstacle list, it holds (hold_without_pose) or skips.
  /// Otherwise it drives: the route progress moves to the ego, and the input carries the time
  /// since the first driven tick, @p now_ns, the ego, the route's command, the newest camera
  /// image, the obstacles and lights.
  ControlTick Tick(std::int64_t now_ns);

  const RouteProgress& progress() const { return route_; }

 private:
  bool CanDrive(std::int64_t now_ns) const;

  RouteProgress route_;
  ControlStateConfig config_;
  std::optional<EgoState> ego_;
  bool have_obstacles_ = false;
  std::vector<Obstacle> obstacles_;
  std::map<std::string, world::LightState> lights_;
  std::optional<CameraImage> camera_;
  std::optional<std::int64_t> start_ns_;  // the first driven tick
};

/// One command per instant: the gateway rejects a command whose stamp is not after the last.
class CommandStamps {
 public:
  /// Whether a command stamped @p now_ns may go: true before the first, then only after it.
  bool IsNew(std::int64_t now_ns) const { return !last_ns_ || now_ns > *last_ns_; }
  void Sent(std::int64_t now_ns) { last_ns_ = now_ns; }

 private:
  std::optional<std::int64_t> last_ns_;
};

/// Until the first command, every input tries to drive: a sim holding its clock until a
/// first command arrives ticks the control timer only once. True while @p commands_sent is 0
/// and the node's clock has started (@p now_ns > 0).
bool ShouldTryFirstCommand(std::uint64_t commands_sent, std::int64_t now_ns);

}  // namespace svr::policy
