#include "svr/scenario/episode_monitor.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "svr/world/road_geometry.h"

namespace svr::scenario {
namespace {

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double length2 = d.squaredNorm();
  const double t = length2 > 0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// Orders a quad counter-clockwise (the mitred edges of a road run either way).
std::array<Eigen::Vector2d, 4> CounterClockwise(std::array<Eigen::Vector2d, 4> q) {
  double area = 0;
  for (int i = 0; i < 4; ++i) area += Cross(q[i], q[(i + 1) % 4]);
  if (area < 0) std::reverse(q.begin(), q.end());
  return q;
}

}  // namespace

PavedArea::PavedArea(const world::World& world) {
  for (const world::Road& road : world.roads) {
    const double half = world::RoadWidth(road) / 2;
    const std::vector<Eigen::Vector2d> left = world::OffsetPolyline(road.centerline, road.closed, half);
    const std::vector<Eigen::Vector2d> right = world::OffsetPolyline(road.centerline, road.closed, -half);
    const std::size_t n = road.centerline.size();
    const std::size_t segments = road.closed ? n : n - 1;
    for (std::size_t k = 0; k < segments; ++k) {
      const std::size_t j = (k + 1) % n;
      quads_.push_back(CounterClockwise({right[k], right[j], left[j], left[k]}));
    }
  }
  for (const world::Intersection& square : world.intersections) {
    const double h = square.size_m / 2;
    const Eigen::Vector2d u(std::cos(square.yaw), std::sin(square.yaw));
    const Eigen::Vector2d v(-u.y(), u.x());
    quads_.push_back(CounterClockwise({square.center - h * u - h * v, square.center + h * u - h * v,
                                       square.center + h * u + h * v, square.center - h * u + h * v}));
  }
}

double PavedArea::OutsideDistance(const Eigen::Vector2d& p_W) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : quads_) {
    bool inside = true;
    double distance = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d& a = q[i];
      const Eigen::Vector2d& b = q[(i + 1) % 4];
      if (Cross(b - a, p_W - a) < 0) inside = false;
      distance = std::min(distance, SegmentDistance(p_W, a, b));
    }
    if (inside) return 0;
    best = std::min(best, distance);
  }
  return best;
}

void EpisodeMonitorConfig::Validate() const {
  if (!(road_exit_tolerance_m >= 0 && road_exit_tolerance_m <= 0.5)) {
    throw std::invalid_argument("EpisodeMonitorConfig.road_exit_tolerance_m must be in [0, 0.5], got " +
                                Number(road_exit_tolerance_m));
  }
  if (!(same_contact_window_s >= 0 && same_contact_window_s <= 10)) {
    throw std::invalid_argument("EpisodeMonitorConfig.same_contact_window_s must be in [0, 10] s, got " +
                                Number(same_contact_window_s));
  }
  progress.Validate();
}

EpisodeMonitor::EpisodeMonitor(const world::World& world, Route route, const vehicle::VehicleParams& params,
                               const EpisodeMonitorConfig& config)
    : world_(world), params_(params), config_(config), paved_(world), progress_(world, std::move(route), config.progress) {
  config_.Validate();
  params_.Validate();
}

void EpisodeMonitor::Update(double t_s, const vehicle::VehicleState& ego, const ScenarioRunner& runner) {
  Update(t_s, ego, runner.agents(), runner.collisions());
}

bool LeadsEgo(const AgentState& agent, const vehicle::VehicleState& ego, const vehicle::VehicleParams& params) {
  const Eigen::Vector2d heading(std::cos(ego.yaw), std::sin(ego.yaw));
  const Eigen::Vector2d offset = agent.footprint.center - Eigen::Vector2d(ego.x, ego.y);
  const Eigen::Vector2d left(-heading.y(), heading.x());
  const vehicle::Footprint& other = agent.footprint;
  // The agent's half extent across the ego's heading, whatever its own orientation.
  const double other_half_width =
      std::abs(other.half_length * other.AxisX().dot(left)) + std::abs(other.half_width * other.AxisY().dot(left));
  return offset.dot(heading) > 0 && std::abs(offset.dot(left)) < 0.5 * params.width_m + other_half_width;
}

void EpisodeMonitor::Update(double t_s, const vehicle::VehicleState& ego, const std::vector<AgentState>& agents,
                            const std::vector<Collision>& collisions) {
  const Eigen::Vector2d p(ego.x, ego.y);
  if (!started_) {
    started_ = true;
    start_t_ = t_s;
    last_p_ = p;
  }
  distance_m_ += (p - last_p_).norm();
  last_p_ = p;
  last_t_ = t_s;
  progress_.Update(t_s, p, ego.yaw);

  // Closest approaches, before collisions are read so a contact sees the TTC that led to it.
  for (const AgentState& agent : agents) {
    AgentRecord& record = agents_[agent.id];
    record.min_gap_m = std::min(record.min_gap_m, agent.ego_distance_m);
    record.min_ttc_s = std::min(record.min_ttc_s, agent.time_to_collision_s);
    min_gap_m_ = std::min(min_gap_m_, agent.ego_distance_m);
    min_ttc_s_ = std::min(min_ttc_s_, agent.time_to_collision_s);
    if (ego.speed > kMinTimeGapSpeedMps && LeadsEgo(agent, ego, params_)) {
      const double time_gap_s = agent.ego_distance_m / ego.speed;
      record.min_time_gap_s = std::min(record.min_time_gap_s, time_gap_s);
      min_time_gap_s_ = std::min(min_time_gap_s_, time_gap_s);
    }
  }
  for (; collisions_seen_ < collisions.size(); ++collisions_seen_) {
    const Collision& c = collisions[collisions_seen_];
    if (c.first != "ego") continue;  // agent-agent contacts are the script's business
    if (SeenByOtherJudge(c.other, c.time_s, false)) continue;
    CollisionRecord record;
    record.time_s = c.time_s;
    record.other = c.other;
    const auto it = agents_.find(c.other);
    record.with_agent = it != agents_.end();
    if (record.with_agent) record.min_ttc_before_s = it->second.min_ttc_s;
    record.ego_speed_mps = ego.speed;
    collisions_.push_back(record);
  }

  // Road exits: the farthest footprint corner off the paving.
  double outside = 0;
  for (const Eigen::Vector2d& corner : vehicle::FootprintOf(ego, params_).Corners()) {
    outside = std::max(outside, paved_.OutsideDistance(corner));
  }
  outside_m_ = outside;
  const bool out = outside > config_.road_exit_tolerance_m;
  if (out && !outside_) road_exits_.push_back({t_s, -1, p, outside});
  if (out) road_exits_.back().max_outside_m = std::max(road_exits_.back().max_outside_m, outside);
  if (!out && outside_) road_exits_.back().end_s = t_s;
  outside_ = out;
}

bool EpisodeMonitor::SeenByOtherJudge(const std::string& other, double time_s, bool physical) const {
  for (const CollisionRecord& record : collisions_) {
    if (record.other == other && record.physical != physical &&
        std::abs(record.time_s - time_s) <= config_.same_contact_window_s) {
      return true;
    }
  }
  return false;
}

void EpisodeMonitor::UpdatePhysicalContacts(const std::vector<PhysicalContact>& contacts) {
  for (; contacts_seen_ < contacts.size(); ++contacts_seen_) {
    const PhysicalContact& c = contacts[contacts_seen_];
    if (SeenByOtherJudge(c.other, c.time_s, true)) continue;
    CollisionRecord record;
    record.time_s = c.time_s;
    record.other = c.other;
    const auto it = agents_.find(c.other);
    record.with_agent = it != agents_.end();
    if (record.with_agent) record.min_ttc_before_s = it->second.min_ttc_s;
    record.ego_speed_mps = c.ego_speed_mps;
    record.physical = true;
    collisions_.push_back(record);
  }
}

EpisodeOutcome EpisodeMonitor::Outcome(double min_progress_m) const {
  EpisodeOutcome outcome;
  outcome.duration_s = last_t_ - start_t_;
  outcome.distance_m = distance_m_;
  outcome.progress_m = progress_.progress_m();
  outcome.collisions = static_cast<int>(collisions_.size());
  outcome.physical_collisions = static_cast<int>(
      std::count_if(collisions_.begin(), collisions_.end(), [](const CollisionRecord& c) { return c.physical; }));
  outcome.road_exits = static_cast<int>(road_exits_.size());
  outcome.missed_turns = static_cast<int>(progress_.missed_turns().size());
  outcome.min_ttc_s = min_ttc_s_;
  outcome.min_gap_m = min_gap_m_;
  outcome.min_time_gap_s = min_time_gap_s_;
  std::string reason;
  const auto add = [&reason](const std::string& text) { reason += (reason.empty() ? "" : "; ") + text; };
  for (const CollisionRecord& c : collisions_) {
    add("collision with " + c.other + " at " + Number(c.time_s) + " s" + (c.physical ? " (physical world)" : ""));
  }
  for (const RoadExit& e : road_exits_) {
    add("left the road at " + Number(e.start_s) + " s at (" + Number(e.where_W.x()) + ", " + Number(e.where_W.y()) +
        "), " + Number(e.max_outside_m) + " m off");
  }
  for (const MissedTurn& m : progress_.missed_turns()) {
    add("missed the turn at " + m.junction + " at " + Number(m.time_s) + " s onto " + m.expected.road + " lane " +
        std::to_string(m.expected.lane) + " (on " + (m.actual_road.empty() ? std::string("no lane") : m.actual_road) + ")");
  }
  if (outcome.progress_m < min_progress_m) {
    add("progressed " + Number(outcome.progress_m) + " m along the route, less than " + Number(min_progress_m) + " m");
  }
  outcome.reason = reason;
  outcome.passed = reason.empty();
  return outcome;
}

}  // namespace svr::scenario
