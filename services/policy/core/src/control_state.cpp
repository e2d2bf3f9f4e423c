#include "svr/policy/control_state.h"

#include <limits>
#include <utility>

namespace svr::policy {

namespace {

constexpr double kSecondsPerNanosecond = 1e-9;

}  // namespace

DriveDecision HoldDecision() {
  DriveDecision decision;
  decision.actuators.brake = 1;
  decision.reason = kHoldReason;
  return decision;
}

RouteProgress::RouteProgress(scenario::Route route, double announce_distance_m)
    : route_(std::move(route)), announce_distance_m_(announce_distance_m) {}

void RouteProgress::Update(const Eigen::Vector2d& p_W_ego) {
  const double s_hint = valid_ ? s_ : route_.start_s();
  s_ = route_.ProjectNear(p_W_ego, s_hint, kProjectionBehindM, kProjectionAheadM).s_m;
  valid_ = true;
  command_ = route_.CommandAt(s_, announce_distance_m_);
}

void RouteProgress::Relocate(double s_m) {
  if (!std::isfinite(s_m)) throw std::invalid_argument("RouteProgress::Relocate: non-finite s");
  s_ = s_m;
  valid_ = true;
  command_ = route_.CommandAt(s_, announce_distance_m_);
}

std::optional<RouteReport> RouteProgress::Report() const {
  if (!valid_) return std::nullopt;
  RouteReport report;
  report.command = command_;
  const scenario::Junction* next = route_.NextJunction(s_);
  report.junction = next != nullptr && command_ != HighLevelCommand::kFollowLane ? next->intersection : "";
  report.distance_to_junction_m =
      next != nullptr ? route_.Ahead(s_, next->s_enter_m) : std::numeric_limits<double>::infinity();
  report.progress_m = s_ - route_.start_s();
  report.length_m = route_.Length();
  return report;
}

ControlState::ControlState(scenario::Route route, const ControlStateConfig& config)
    : route_(std::move(route), config.announce_distance_m), config_(config) {}

void ControlState::SetObstacles(std::vector<Obstacle> obstacles) {
  obstacles_ = std::move(obstacles);
  have_obstacles_ = true;
}

bool ControlState::CanDrive(std::int64_t now_ns) const {
  const bool fresh = ego_ && now_ns - ego_->stamp_ns <= kMaxPoseAgeNs;
  return fresh && (!config_.privileged || have_obstacles_);
}

ControlTick ControlState::Tick(std::int64_t now_ns) {
  ControlTick tick;
  if (!CanDrive(now_ns)) {
    tick.action = config_.hold_without_pose ? TickAction::kHold : TickAction::kSkip;
    return tick;
  }
  if (!start_ns_) start_ns_ = now_ns;
  route_.Update(Eigen::Vector2d(ego_->pose.x, ego_->pose.y));
  tick.action = TickAction::kDrive;
  tick.input.time_s = static_cast<double>(now_ns - *start_ns_) * kSecondsPerNanosecond;
  tick.input.now_ns = now_ns;
  tick.input.ego_pose = ego_->pose;
  tick.input.ego_speed_mps = ego_->speed_mps;
  tick.input.command = route_.command();
  tick.input.camera = camera_;
  tick.input.obstacles = obstacles_;
  tick.input.lights = lights_;
  return tick;
}

bool ShouldTryFirstCommand(std::uint64_t commands_sent, std::int64_t now_ns) {
  return commands_sent == 0 && now_ns > 0;
}

}  // namespace svr::policy
