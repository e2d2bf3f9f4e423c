#include "svr/policy/expert_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace svr::policy {
namespace {

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string Metres(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f m", value);
  return text;
}

// Speeds below this count as standing still, m/s (the model's own stop event is exact; this
// only absorbs rounding).
constexpr double kStandstillMps = 1e-3;
// A stop line this far behind the front bumper has been passed, m.
constexpr double kPassedStopLineM = 0.1;
// Stand still (rather than creep) when this close to IDM's standstill gap and this slow, m
// and m/s: 2 cm is below what anyone could see of a LIMO's stopping point.
constexpr double kSettleGapM = 0.02;
constexpr double kSettleSpeedMps = 0.05;
// An obstacle's acceleration is its velocity change since the previous decision if that was at
// most this long ago, s; after a longer gap the old velocity says nothing about now.
constexpr double kMaxAccelerationBaseS = 0.5;
// Windows of the route tracker behind / ahead of the last s, m (see RouteProgressConfig).
constexpr double kTrackBehindM = 0.5;
constexpr double kTrackAheadM = 1.5;

// A lead for the IDM: the gap from the front bumper to it along the route and its speed
// along the route.
struct Lead {
  double gap_m = 0;
  double speed_mps = 0;
  std::string reason;
  bool road_user = false;  ///< an obstacle (whose time to collision counts), not a line
};

double IdmAccel(const ExpertConfig& c, double v, double v0, const Lead* lead) {
  double a = c.max_accel_m_s2 * (1 - std::pow(v / v0, 4));
  if (lead != nullptr) {
    const double s_star = c.min_gap_m + std::max(0.0, v * c.time_headway_s + v * (v - lead->speed_mps) /
                                                                            (2 * std::sqrt(c.max_accel_m_s2 *
                                                                                           c.comfortable_decel_m_s2)));
    // A road user may have moved since the input was sensed; a stop line has not.
    const double closing_mps = lead->road_user ? std::max(0.0, v - lead->speed_mps) : 0.0;
    const double gap = std::max(lead->gap_m - closing_mps * c.reaction_time_s, 1e-3);
    a -= c.max_accel_m_s2 * (s_star / gap) * (s_star / gap);
  }
  return a;
}

// The tracker step shared by the expert and the cruise: the rear axle's s along the route.
double Track(const scenario::Route& route, const PolicyInput& input, double s, bool started) {
  const Eigen::Vector2d p(input.ego_pose.x, input.ego_pose.y);
  const double extra = started ? 0.0 : 1.0;
  return route.ProjectNear(p, started ? s : route.start_s(), kTrackBehindM + extra, kTrackAheadM + extra).s_m;
}

// Where constant acceleration takes a body in @p tau_s, m: v tau + a tau^2 / 2, except that a
// braking body stops rather than reverses (the time it takes to stop bounds tau).
Eigen::Vector2d PredictedDisplacement(const Eigen::Vector2d& velocity, const Eigen::Vector2d& accel, double tau_s) {
  const double along = accel.dot(velocity);
  if (along < 0) tau_s = std::min(tau_s, velocity.squaredNorm() / -along);
  return tau_s * velocity + 0.5 * tau_s * tau_s * accel;
}

double Lookahead(const ExpertConfig& c, double v) {
  return std::clamp(c.lookahead_base_m + c.lookahead_per_speed_s * v, c.lookahead_min_m, c.lookahead_max_m);
}

// Free-road speed: the target, lowered for the tightest curve within the stopping distance
// (plus the look-ahead) so the ego is slow enough when it gets there.
double CurveSpeed(const ExpertConfig& c, const scenario::Route& route, double s, double v) {
  const double horizon = v * v / (2 * c.comfortable_decel_m_s2) + Lookahead(c, v) + 0.3;
  const double kappa = route.MaxCurvature(s, s + horizon);
  double v0 = c.target_speed_mps;
  if (kappa > 1e-6) v0 = std::min(v0, std::sqrt(c.max_lateral_accel_m_s2 / kappa));
  return std::max(v0, 0.05);
}

// The route end as a lead: the front bumper stops 5 cm before the end of an open route.
std::optional<Lead> RouteEnd(const ExpertConfig& c, const scenario::Route& route, double s, double front_m) {
  if (route.closed()) return std::nullopt;
  const double gap = route.Length() - s - front_m - 0.05;
  if (gap > c.sensing_range_m) return std::nullopt;
  return Lead{gap + c.min_gap_m, 0, "route end"};
}

}  // namespace

void ExpertConfig::Validate(const vehicle::VehicleParams& params) const {
  const auto check = [](bool ok, const char* name, double value, const std::string& rule) {
    if (!ok || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("ExpertConfig.") + name + " must be " + rule + ", got " + Number(value));
    }
  };
  check(target_speed_mps > 0 && target_speed_mps <= params.max_speed_m_s, "target_speed_mps", target_speed_mps,
        "in (0, VehicleParams::max_speed_m_s = " + Number(params.max_speed_m_s) + "]");
  check(max_lateral_accel_m_s2 > 0, "max_lateral_accel_m_s2", max_lateral_accel_m_s2, "> 0");
  check(lookahead_base_m >= 0, "lookahead_base_m", lookahead_base_m, ">= 0");
  check(lookahead_per_speed_s >= 0, "lookahead_per_speed_s", lookahead_per_speed_s, ">= 0");
  check(lookahead_min_m > 0.05, "lookahead_min_m", lookahead_min_m, "> 0.05");
  check(lookahead_max_m >= lookahead_min_m, "lookahead_max_m", lookahead_max_m, ">= lookahead_min_m");
  const double reachable = params.max_accel_m_s2 - params.rolling_resistance_m_s2;
  check(max_accel_m_s2 > 0 && max_accel_m_s2 <= reachable + 1e-12, "max_accel_m_s2", max_accel_m_s2,
        "in (0, max_accel_m_s2 - rolling_resistance_m_s2 = " + Number(reachable) + "] of the vehicle");
  check(comfortable_decel_m_s2 > 0 && comfortable_decel_m_s2 <= params.max_brake_decel_m_s2,
        "comfortable_decel_m_s2", comfortable_decel_m_s2,
        "in (0, VehicleParams::max_brake_decel_m_s2 = " + Number(params.max_brake_decel_m_s2) + "]");
  check(min_gap_m > 0, "min_gap_m", min_gap_m, "> 0");
  check(time_headway_s >= 0, "time_headway_s", time_headway_s, ">= 0");
  check(reaction_time_s >= 0 && reaction_time_s <= 2, "reaction_time_s", reaction_time_s, "in [0, 2]");
  check(sensing_range_m > 0, "sensing_range_m", sensing_range_m, "> 0");
  check(corridor_margin_m >= 0, "corridor_margin_m", corridor_margin_m, ">= 0");
  check(prediction_horizon_s >= 0, "prediction_horizon_s", prediction_horizon_s, ">= 0");
  check(prediction_step_s > 0, "prediction_step_s", prediction_step_s, "> 0");
  check(max_predicted_accel_m_s2 >= 0 && max_predicted_accel_m_s2 <= 20, "max_predicted_accel_m_s2",
        max_predicted_accel_m_s2, "in [0, 20]");
  check(conflict_buffer_m >= 0, "conflict_buffer_m", conflict_buffer_m, ">= 0");
  check(stop_line_margin_m >= 0, "stop_line_margin_m", stop_line_margin_m, ">= 0");
  check(announce_distance_m >= 0, "announce_distance_m", announce_distance_m, ">= 0");
  check(hold_brake >= 0 && hold_brake <= 1, "hold_brake", hold_brake, "in [0, 1]");
}

vehicle::ActuatorCommand LongitudinalCommand(const vehicle::VehicleParams& params, double speed_mps,
                                             double accel_m_s2, double hold_brake) {
  vehicle::ActuatorCommand command;
  const double v = std::abs(speed_mps);
  if (v < kStandstillMps) {
    // At rest the resistances hold the vehicle like static friction: drive must beat rolling.
    if (accel_m_s2 > 1e-6) {
      command.throttle = std::clamp((accel_m_s2 + params.rolling_resistance_m_s2) / params.max_accel_m_s2, 0.0, 1.0);
    } else {
      command.brake = hold_brake;
    }
    return command;
  }
  // a = throttle * max_accel - brake * max_brake - rolling - drag * v  (bicycle.h, step 2).
  const double needed = accel_m_s2 + params.rolling_resistance_m_s2 + params.drag_per_s * v;
  if (needed >= 0) {
    command.throttle = std::clamp(needed / params.max_accel_m_s2, 0.0, 1.0);
  } else {
    command.brake = std::clamp(-needed / params.max_brake_decel_m_s2, 0.0, 1.0);
  }
  return command;
}

double PurePursuitSteer(const scenario::Route& route, const vehicle::VehicleParams& params, const world::Pose2& ego,
                        double s_m, double lookahead_m) {
  const Eigen::Vector2d p(ego.x, ego.y);
  const Eigen::Vector2d goal = route.path().PointAt(s_m + lookahead_m);
  const Eigen::Vector2d to_goal = goal - p;
  const double distance = to_goal.norm();
  if (distance < 1e-3) return 0;
  const double alpha = std::atan2(to_goal.y(), to_goal.x()) - ego.yaw;
  // Pure pursuit: the arc through the rear axle, tangent to the heading, through the goal.
  const double kappa = 2 * std::sin(alpha) / distance;
  const double delta = std::atan(kappa * params.wheelbase_m);
  return std::clamp(delta / params.max_steer_rad, -1.0, 1.0);
}

ExpertDriver::ExpertDriver(scenario::Route route, const vehicle::VehicleParams& params, const ExpertConfig& config)
    : route_(std::move(route)), params_(params), config_(config) {
  params_.Validate();
  config_.Validate(params_);
  s_ = route_.start_s();
}

std::map<std::string, Eigen::Vector2d> ExpertDriver::TrackAccelerations(const PolicyInput& input) {
  std::map<std::string, Eigen::Vector2d> accelerations;
  std::map<std::string, SeenObstacle> seen;
  for (const Obstacle& obstacle : input.obstacles) {
    Eigen::Vector2d accel = Eigen::Vector2d::Zero();
    const auto before = seen_.find(obstacle.id);
    if (before != seen_.end()) {
      const double dt = input.time_s - before->second.time_s;
      if (dt > 0 && dt <= kMaxAccelerationBaseS) accel = (obstacle.velocity_W - before->second.velocity_W) / dt;
    }
    const double norm = accel.norm();
    if (!std::isfinite(norm)) accel.setZero();
    if (norm > config_.max_predicted_accel_m_s2) accel *= config_.max_predicted_accel_m_s2 / norm;
    accelerations[obstacle.id] = accel;
    seen[obstacle.id] = {input.time_s, obstacle.velocity_W};
  }
  seen_ = std::move(seen);
  return accelerations;
}

DriveDecision ExpertDriver::Decide(const PolicyInput& input) {
  s_ = Track(route_, input, s_, started_);
  started_ = true;
  const ExpertConfig& c = config_;
  const double v = std::max(0.0, input.ego_speed_mps);
  DriveDecision decision;
  decision.command = route_.CommandAt(s_, c.announce_distance_m);
  decision.actuators.steer = PurePursuitSteer(route_, params_, input.ego_pose, s_, Lookahead(c, v));

  // Everything ahead is measured from the front bumper, front_m ahead of the rear axle.
  const double front_m = params_.footprint_center_offset_m + params_.length_m / 2;
  const double half_corridor = params_.width_m / 2 + c.corridor_margin_m;
  const double v0 = CurveSpeed(c, route_, s_, v);
  std::vector<Lead> leads;

  // Obstacles: now, and predicted with constant velocity over the horizon.
  const std::map<std::string, Eigen::Vector2d> accelerations = TrackAccelerations(input);
  for (const Obstacle& obstacle : input.obstacles) {
    const Eigen::Vector2d accel_W = accelerations.at(obstacle.id);
    const Eigen::Vector2d u(std::cos(obstacle.pose.yaw), std::sin(obstacle.pose.yaw));
    const Eigen::Vector2d w(-u.y(), u.x());
    const Eigen::Vector2d center(obstacle.pose.x, obstacle.pose.y);
    const Eigen::Vector2d half_u = obstacle.size.x() / 2 * u;
    const Eigen::Vector2d half_w = obstacle.size.y() / 2 * w;
    const int steps = static_cast<int>(std::floor(c.prediction_horizon_s / c.prediction_step_s + 1e-9));
    for (int step = 0; step <= steps; ++step) {
      const double tau = step * c.prediction_step_s;
      const Eigen::Vector2d at = center + PredictedDisplacement(obstacle.velocity_W, accel_W, tau);
      double ds_min = std::numeric_limits<double>::infinity();
      double ds_max = -ds_min;
      double lat_min = ds_min;
      double lat_max = -ds_min;
      const Eigen::Vector2d corners[] = {at + half_u + half_w, at + half_u - half_w, at - half_u + half_w,
                                         at - half_u - half_w};
      for (const Eigen::Vector2d& corner : corners) {
        const world::PathProjection on =
            route_.ProjectNear(corner, s_, kTrackBehindM, front_m + c.sensing_range_m + 1.0);
        const double ds = route_.Ahead(s_, on.s_m);
        ds_min = std::min(ds_min, ds);
        ds_max = std::max(ds_max, ds);
        lat_min = std::min(lat_min, on.lateral_m);
        lat_max = std::max(lat_max, on.lateral_m);
      }
      const bool in_corridor = lat_min <= half_corridor && lat_max >= -half_corridor;
      if (!in_corridor || ds_max <= front_m || ds_min > front_m + c.sensing_range_m) continue;
      // Now in the corridor, or (predicted) entering it where the ego will be by then.
      // Entering farther ahead of the ego than the gap it wants to keep (IDM's s0 + v T) is no
      // conflict; closer, even a faster car cutting in takes headway the ego must give up now.
      // Where the ego may be by then: moving off from a stop line it is faster than now.
      const double wanted_gap_m = std::max(c.conflict_buffer_m, c.min_gap_m + v * c.time_headway_s);
      const double ego_reach_m = std::min(v * tau + 0.5 * c.max_accel_m_s2 * tau * tau, std::max(v, v0) * tau);
      if (step > 0 && front_m + ego_reach_m + wanted_gap_m < ds_min) continue;
      const double heading = route_.path().HeadingAt(s_ + std::max(ds_min, 0.0));
      const double along = obstacle.velocity_W.dot(Eigen::Vector2d(std::cos(heading), std::sin(heading)));
      Lead lead;
      lead.gap_m = ds_min - front_m;
      lead.speed_mps = step == 0 ? std::max(0.0, along) : std::max(0.0, std::min(along, v));
      lead.reason = (step == 0 ? "follow " : "yield to ") + obstacle.id + " gap " + Metres(lead.gap_m);
      lead.road_user = true;
      leads.push_back(lead);
      break;
    }
  }

  // Stop lines whose light says stop.
  for (const scenario::RouteStop& stop : route_.stops()) {
    if (stop.traffic_light.empty()) continue;
    const auto it = input.lights.find(stop.traffic_light);
    if (it == input.lights.end() || it->second == world::LightState::kGreen) continue;
    const double gap = route_.Ahead(s_, stop.s_m) - front_m - c.stop_line_margin_m;
    if (gap < -kPassedStopLineM || gap > c.sensing_range_m) continue;
    const bool red = it->second == world::LightState::kRed;
    // Red: stop unless even full braking cannot (then going on is safer). Yellow: stop only
    // if a comfortable stop fits.
    const double decel = red ? params_.max_brake_decel_m_s2 : c.comfortable_decel_m_s2;
    if (v * v / (2 * decel) > gap + (red ? c.stop_line_margin_m : 0.0)) continue;
    leads.push_back({gap + c.min_gap_m, 0, std::string(red ? "red" : "yellow") + " light " + stop.traffic_light});
  }
  if (const auto end = RouteEnd(c, route_, s_, front_m)) leads.push_back(*end);

  double accel = IdmAccel(c, v, v0, nullptr);
  decision.reason = v0 < c.target_speed_mps - 1e-9 ? "curve" : "cruise";
  const Lead* limiting = nullptr;
  for (const Lead& lead : leads) {
    const double a = IdmAccel(c, v, v0, &lead);
    if (a < accel) {
      accel = a;
      limiting = &lead;
      decision.reason = lead.reason;
    }
  }
  // IDM approaches a standing lead asymptotically; within kSettleGapM of s0 and nearly stopped,
  // stand still instead of creeping.
  if (limiting != nullptr && limiting->speed_mps < kSettleSpeedMps && v < kSettleSpeedMps &&
      limiting->gap_m < c.min_gap_m + kSettleGapM) {
    accel = -params_.max_brake_decel_m_s2;
  }
  accel = std::clamp(accel, -params_.max_brake_decel_m_s2, c.max_accel_m_s2);
  decision.actuators = [&] {
    vehicle::ActuatorCommand longitudinal = LongitudinalCommand(params_, v, accel, c.hold_brake);
    longitudinal.steer = decision.actuators.steer;
    return longitudinal;
  }();
  return decision;
}

CruiseDriver::CruiseDriver(scenario::Route route, const vehicle::VehicleParams& params, const ExpertConfig& config)
    : route_(std::move(route)), params_(params), config_(config) {
  params_.Validate();
  config_.Validate(params_);
  s_ = route_.start_s();
}

DriveDecision CruiseDriver::Decide(const PolicyInput& input) {
  s_ = Track(route_, input, s_, started_);
  started_ = true;
  const double v = std::max(0.0, input.ego_speed_mps);
  DriveDecision decision;
  decision.command = route_.CommandAt(s_, config_.announce_distance_m);
  const double front_m = params_.footprint_center_offset_m + params_.length_m / 2;
  double accel = IdmAccel(config_, v, CurveSpeed(config_, route_, s_, v), nullptr);
  decision.reason = "blind cruise";
  if (const auto end = RouteEnd(config_, route_, s_, front_m)) {
    const double a = IdmAccel(config_, v, config_.target_speed_mps, &*end);
    if (a < accel) {
      accel = a;
      decision.reason = end->reason;
    }
  }
  accel = std::clamp(accel, -params_.max_brake_decel_m_s2, config_.max_accel_m_s2);
  decision.actuators = LongitudinalCommand(params_, v, accel, config_.hold_brake);
  decision.actuators.steer = PurePursuitSteer(route_, params_, input.ego_pose, s_, Lookahead(config_, v));
  return decision;
}

}  // namespace svr::policy
